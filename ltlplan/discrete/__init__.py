"""ltlplan.discrete — DIS-PLAN: discrete plans over the cell graph.

* :class:`Candidate` — a path ``c_0..c_K`` and the loop index (or None); the graph as data
  (:mod:`ltlplan.discrete.paths`);
* :class:`PathEncoder` — the incremental SAT machinery shared by the encoders (:mod:`ltlplan.discrete.incremental`);
* :class:`BmcEncoder` — incremental linear BMC encoding of any LTL formula (lassos and loop-free paths);
* :class:`ReachEncoder`, :func:`reach_avoid_form` — the direct encoding of ``F goal`` / ``stay U goal``;
* :func:`make_encoder` — the encoder a mission uses: reach-avoid when it applies, else BMC (LTL or LTLf);
* :func:`ltl_to_gba`, :class:`GBA`, :class:`Transition` — LTL to a generalized Büchi automaton;
* :func:`graph_satisfiable`, :class:`Witness` — exact decision whether some run of the graph satisfies a formula
  (None proves ``unsat`` at every bound); :func:`gba_accepts_lasso` — automaton acceptance of a lasso word.
"""

from ltlplan.discrete.automaton import GBA, Transition, ltl_to_gba
from ltlplan.discrete.bmc import BmcEncoder
from ltlplan.discrete.choose import make_encoder
from ltlplan.discrete.incremental import PathEncoder
from ltlplan.discrete.paths import Candidate
from ltlplan.discrete.product import Witness, gba_accepts_lasso, graph_satisfiable
from ltlplan.discrete.reach import ReachAvoid, ReachEncoder, reach_avoid_form

__all__ = [
    "BmcEncoder", "Candidate", "PathEncoder", "ReachAvoid", "ReachEncoder", "make_encoder", "reach_avoid_form",
    "GBA", "Transition", "ltl_to_gba", "Witness", "graph_satisfiable", "gba_accepts_lasso",
]
