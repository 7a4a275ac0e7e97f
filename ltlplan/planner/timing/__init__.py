r"""The timing search: durations for a visit sequence, chosen by the LP.

For a formula without ``X`` the truth of a run depends only on its *visits*:
the cell sequence with repeats collapsed.  So the discrete side may pick the
visits ``v_0 .. v_m`` and this module picks how many samples each gets.

**Convention** (the expanded candidate).  Durations ``d_i >= 1`` (samples per
visit) expand the visits into the candidate

.. math::

    \underbrace{v_0 .. v_0}_{d_0}\ \underbrace{v_1 .. v_1}_{d_1}\ \dots\ \underbrace{v_m .. v_m}_{d_m}

* finite run (``loop_visit=None``): exactly these samples, loop None,
  ``K = Σ d_i - 1``;
* lasso (``loop_visit=j``, ``0 <= j <= m``): the run is ``v_0 .. v_m`` then
  ``v_j .. v_m`` forever, every lap with the same durations ``d_j .. d_m``.
  ``v_m`` must be adjacent to ``v_j`` (so ``v_m != v_j``) unless ``j = m``
  ("stay in ``v_m``").  The loop sample is the *middle* of visit j,
  ``l = d_0 + … + d_{j-1} + o`` with ``o = floor(d_j / 2)``; the candidate
  appends ``r = o`` samples of ``v_j`` (the next lap's arrival) and the
  closure sample ``c_K = v_j``, so ``K = Σ d_i + o``, ``cells[K] == cells[l]``
  and the LP's closure ``x_K = x_l``.  Each lap is ``c_l .. c_{K-1}``: the
  ``d_j - o`` samples of visit j from the loop point, visits ``j+1 .. m``,
  and ``o`` samples of ``v_j`` again — ``d_j`` in all, like the first pass.
  (Why the middle: at the first sample of visit j the lap would have to
  reach, in the one step from ``v_m``, the state in which the first pass
  entered from ``v_{j-1}``, and with ``j = 0`` that state is ``x̄`` itself.)
  With ``j = m`` the run stays in ``v_m`` on an orbit of period ``d_m``;
* at rest (``rest=True``, which means ``loop_visit = m``): the finite
  samples and one more closure sample ``c_K = v_m`` with ``loop = K - 1``, so
  ``x_K = x_{K-1}``: after its ``d_m`` samples in the last cell the robot
  holds still forever (an equilibrium of the dynamics inside ``v_m``; for a
  double integrator, zero velocity).  ``K = Σ d_i``.  ``d_m`` is free: a
  system with slow hidden modes may need many samples in ``v_m`` to stop.

:func:`collapse` is the inverse: the visits of a candidate (for a lasso, of
``c_0 .. c_{K-1}``, whose repeat is the run) and the visit holding its loop.

**Method** (measured in ``docs/design-timing.md``):

* :func:`estimate` — initial durations without any LP: per visit the distance
  from its entry point to its exit point (the midpoints of the shared facets),
  and the fewest steps in which the dynamics can move that far from rest and
  back to rest (from the input-to-position gains ``P A^j B``); the stop of an
  at-rest ending from the controllability index (:func:`stop_steps`);
* :func:`retime` — repair by measurement: while the candidate's LP is
  infeasible, the visit holding its earliest infeasible sample (the first one
  the robot cannot reach from ``x0``; by warm-started bisection over the
  visits' boundaries, prefixes being monotone) says where time is missing, and
  only the visits just before that sample get longer (more of them when the
  same visit fails again); a lasso whose path is feasible but whose closure is
  not gets longer lap visits (the last visit, for the at-rest ending).  In a
  run of closure failures the Farkas ray of the failed check says whether the
  closure takes part (a warm re-solve), and that hint replaces the dearer
  diagnosis LP, which confirms it every :data:`CONFIRM_EVERY` rounds;
* :func:`compress` — anytime shortening of a feasible timing: one global
  scale by bisection, then per-visit bisection of each duration, every trial
  one :func:`~ltlplan.continuous.check`, never returning anything but a
  timing whose LP was solved feasible.

Side effects on the ``session`` (the run's :class:`~ltlplan.continuous.LpSession`;
None: a new one per call): LP solves are counted in ``session.stats``
(purposes ``"check"`` and ``"timing"``), the session's last candidate solver
is replaced, and a ``deadline`` given here applies to the session's LPs
during the call only (the session's own deadline is restored).
"""

from ltlplan.planner.timing.convention import (CLOSURE_GROWTH, CONFIRM_EVERY, GROWTH, MAX_TOTAL, SCALE_STEPS,
                                              WIDEN_EVERY, Timing, collapse, ending_visit, estimate, expand,
                                              grown, loop_offset, stop_steps)
from ltlplan.planner.timing.repair import retime
from ltlplan.planner.timing.shorten import compress

__all__ = ["Timing", "retime", "compress", "expand", "collapse", "estimate", "stop_steps", "grown", "loop_offset",
           "ending_visit", "MAX_TOTAL", "GROWTH", "CLOSURE_GROWTH", "SCALE_STEPS", "WIDEN_EVERY", "CONFIRM_EVERY"]
