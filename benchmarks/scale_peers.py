"""The peers of the "Scale" curves: the one-shot MILP and OMPL's KPIECE1 on the points they can plan.

Both peers plan reach missions only (``F goal`` with a free end), so they run on
the curves whose spec is that mission — :data:`PEER_CURVES` — and on the same
worlds (``benchmarks.scale.problem``), with the same time limit a point, each
point in a child process of its own like ltlplan's.  The MILP's time includes
the abstraction (``ltlplan.abstraction.abstract``) it plans over, as ltlplan's
total does; OMPL's is the planner's call in its process (one seed, the first:
KPIECE1 was OMPL's best planner on the seed's mazes, and ``ompl`` 2.x cannot
construct SST).  A peer's trajectory counts only after
:func:`benchmarks.peers.check_reach` on the world's exact predicates.
"""

from __future__ import annotations

import os
import time

#: The curves whose mission the peers plan (``F goal``, free end).
PEER_CURVES = ("boxes", "n")
#: The peers, by the name their column carries.
PEERS = ("milp", "ompl-KPIECE1")
#: The OMPL seed of every point.
OMPL_SEED = 1


def measure_peer(peer: str, curve: str, x: int, timeout: float, problem) -> dict:
    """One peer on the point ``x`` of ``curve`` in this process; ``problem(curve, x)`` gives the world."""
    from benchmarks.peers import available_planners, solve_milp, solve_ompl
    from ltlplan.abstraction import abstract

    if curve not in PEER_CURVES or peer not in PEERS:
        raise ValueError(f"no peer {peer!r} on curve {curve!r}; peers {PEERS} on {PEER_CURVES}")
    world, _spec = problem(curve, x)
    head = {"curve": curve, "x": x, "peer": peer, "timeout": timeout, "load": round(os.getloadavg()[0], 2)}
    t0 = time.perf_counter()
    if peer == "milp":
        graph = abstract(world)
        res = solve_milp(world, graph, time_limit=max(1.0, timeout - (time.perf_counter() - t0)))
    else:
        planner = peer.split("-", 1)[1]
        if planner not in available_planners():
            return {**head, "status": "not installed"}
        res = solve_ompl(world, planner=planner, seed=OMPL_SEED, time_limit=timeout)
    wall = time.perf_counter() - t0
    return {**head, "status": "sat" if res.solved else str(res.info.get("status")), "wall_s": round(wall, 2),
            "K": res.steps}


def peer_cell(rows: list[dict], peer: str, x: int) -> str:
    """A curve table's entry for ``peer`` at ``x``: seconds and K when solved, else the status (empty: not run)."""
    row = next((r for r in rows if r.get("peer") == peer and r.get("x") == x), None)
    if row is None:
        return ""
    if row.get("status") == "sat":
        return f"{row['wall_s']} (K {row['K']})"
    return f"{row['status']}" + (f" at {row['wall_s']}" if row.get("wall_s") is not None else "")
