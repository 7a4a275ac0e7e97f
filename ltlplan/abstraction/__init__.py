"""World → convex cells and their adjacency graph (the seed's WKSP.ABSTRACT).

* :func:`abstract` — the :class:`CellGraph` of a world's free space (2D: arrangement
  faces, constrained triangulation, Hertel–Mehlhorn; 3D: cutting and greedy merging);
* :class:`CellGraph` — the frozen cells, edges, facets and labels, ``locate``, ``to_networkx()``;
* :func:`locate` — the cells containing a point (:meth:`CellGraph.locate`);
* :func:`cells_to_json` — the cells-file form.

Design and measurements: ``docs/design-abstraction.md``.
"""

from ltlplan.abstraction.cells import Cell
from ltlplan.abstraction.graph import RELATIVE_TOLERANCE, CellGraph, abstract, cells_to_json, locate

__all__ = ["Cell", "CellGraph", "abstract", "locate", "cells_to_json", "RELATIVE_TOLERANCE"]
