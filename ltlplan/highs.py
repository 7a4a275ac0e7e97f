"""HiGHS, the LP solver every stage uses: a silent instance of its core."""

from __future__ import annotations

import highspy


def new_highs():
    """A silent HiGHS instance.

    highspy's ``Highs`` wrapper prints a banner on stdout when constructed (and
    adds Python callbacks we do not use); its pybind core ``_Highs`` has the
    same solver API and is silent, so it is preferred when present.
    """
    core = getattr(getattr(highspy, "_core", None), "_Highs", None)
    h = core() if core is not None else highspy.Highs()
    h.setOptionValue("output_flag", False)
    return h


__all__ = ["new_highs"]
