"""A candidate's first basis from the previous candidate's: the timing search's candidates differ by a few samples.

The timing search (:mod:`ltlplan.planner.timing`) solves a chain of
candidates that share most of their samples: a repair adds samples to one
visit, a shortening trial removes some.  Each new candidate's HiGHS model
would start cold, from the slack basis; instead it starts from the basis the
previous candidate's last solve ended on, carried over row by row and column
by column by what they mean:

* a row by its kind, its step and other step, and its position among the
  rows of that kind and steps (the closure rows by their position alone:
  their step is K, which moves with the candidate);
* a column by its kind, its step, its sign and its position among those.

Rows and columns of the new candidate that the old one lacks start basic
(rows: their slack) and at their lower bound (columns).  HiGHS takes the
basis only when its count of basic variables equals the number of rows (it
does for a candidate grown by samples of its last visit, the closure carried
by position) and repairs a singular one, so the start is a guess that
changes the simplex's path, never a verdict: each LP is solved to its own
feasibility as before.  Only the condensed form is seeded (its models run
without presolve; the sparse form's presolve would discard the basis).
"""

from __future__ import annotations

from typing import Sequence

import numpy as np

from ltlplan.continuous.candidate import CLOSE, CandidateLp

#: A basis is carried only between candidates whose first samples agree on at least this share of the new one's.
SHARED_SHARE = 0.5


def _keys(*columns: np.ndarray) -> list[tuple]:
    """Per entry, its columns' values and its position among the entries with the same values."""
    seen: dict[tuple, int] = {}
    out = []
    for key in zip(*(c.tolist() for c in columns)):
        k = seen.get(key, 0)
        seen[key] = k + 1
        out.append(key + (k,))
    return out


def row_keys(lp: CandidateLp) -> list[tuple]:
    """What each row of ``lp`` means, as a key two candidates' rows share (module docstring)."""
    closure = lp.kind == CLOSE
    return _keys(lp.kind, np.where(closure, -1, lp.step), np.where(closure, -1, lp.other))


def col_keys(lp: CandidateLp) -> list[tuple]:
    """What each column of ``lp`` means, as a key two candidates' columns share."""
    return _keys(lp.col_kind, lp.col_step, lp.col_sign)


def shared_samples(a: Sequence[int], b: Sequence[int]) -> int:
    """The number of first samples in which the cell sequences ``a`` and ``b`` agree."""
    n = min(len(a), len(b))
    same = np.asarray(a[:n]) != np.asarray(b[:n])
    return int(np.argmax(same)) if same.any() else n


def carried_basis(old: CandidateLp, basis, new: CandidateLp, basic, lower) -> tuple[list, list] | None:
    """The row and column statuses of ``new`` carried over from ``basis`` of ``old``; None when they cannot be.

    ``basic`` and ``lower`` are the back end's statuses for a basic variable
    and one at its lower bound.  None when the candidates share less than
    :data:`SHARED_SHARE` of the new one's first samples, when their matrices
    are not of the same form, or when the carried statuses hold a count of
    basic variables other than the new number of rows.
    """
    if old.start != new.start or shared_samples(old.cells, new.cells) < SHARED_SHARE * len(new.cells):
        return None
    rows_of = dict(zip(row_keys(old), basis.row_status))
    cols_of = dict(zip(col_keys(old), basis.col_status))
    rows = [rows_of.get(k, basic) for k in row_keys(new)]
    cols = [cols_of.get(k, lower) for k in col_keys(new)]
    if sum(s == basic for s in rows) + sum(s == basic for s in cols) != len(rows):
        return None
    return rows, cols
