"""What the suite and its sampling section share: the instances, the tasks, the records and the result files.

An :class:`Instance` is one planning problem (a maze of
:func:`benchmarks.scenarios.maze` and a robot); a section is a list of
:class:`Task` s whose records (:func:`plan_record`, :func:`error_record`) carry
the task's key; a result ``{"meta", "config", "records"}`` is written and read
by :func:`save_results` / :func:`load_results` and combined by
:func:`merge_results`.  :mod:`benchmarks.suite` runs the sections,
:mod:`benchmarks.sampling` is one of them; both build on this module.
"""

from __future__ import annotations

import importlib
import json
import math
import os
import re
from dataclasses import dataclass
from importlib import metadata
from pathlib import Path
from typing import Callable

import numpy as np

from benchmarks.scenarios import maze
from benchmarks.systems import random_robot
from ltlplan.errors import InputError, JsonInputError
from ltlplan.world import World

#: Section names, in the order they run.
SECTIONS = ("table1", "fig4", "strategies", "ltl", "encoding", "peers", "sampling", "teams", "scale")


Log = Callable[[str], None]


@dataclass(frozen=True)
class Instance:
    """One planning problem: a maze and a robot.

    ``model`` is ``"unicycle"``, ``"double_integrator"`` or ``"random"`` (then
    ``n`` states from :func:`benchmarks.systems.random_system` with
    ``system_seed``); every instance plans ``F goal``.
    """

    passages: int
    model: str
    n: int = 4
    system_seed: int | None = None
    dt: float = 1.0
    u_max: float = 1.0

    @classmethod
    def parse(cls, name: str) -> "Instance":
        """The instance called ``name`` (the inverse of :attr:`name`)."""
        m = re.fullmatch(r"maze(\d+)-(unicycle|double_integrator)", name)
        if m:
            return cls(int(m.group(1)), m.group(2))
        m = re.fullmatch(r"maze(\d+)-n(\d+)-s(\d+)", name)
        if m:
            return cls(int(m.group(1)), "random", int(m.group(2)), int(m.group(3)))
        raise InputError(f"unknown instance {name!r}: expected mazeK-unicycle, mazeK-double_integrator or mazeK-nN-sS")

    @property
    def name(self) -> str:
        """A short unique name: ``maze4-unicycle``, ``maze2-n50-s3``."""
        if self.model == "random":
            return f"maze{self.passages}-n{self.n}-s{self.system_seed}"
        return f"maze{self.passages}-{self.model}"

    def world_dict(self) -> dict:
        """The world file of this instance."""
        if self.model == "random":
            d = maze(self.passages, dt=self.dt, u_max=self.u_max)
            d["robot"] = random_robot(self.n, seed=int(self.system_seed or 0), dt=self.dt, u_max=self.u_max)
            d["description"] += f" Robot: random controllable system, n = {self.n}, seed {self.system_seed}."
            return d
        return maze(self.passages, model=self.model, dt=self.dt, u_max=self.u_max)

    def world(self):
        """The validated :class:`~ltlplan.world.World`."""
        return World.from_dict(self.world_dict())

    def fields(self) -> dict:
        """The instance's identifying fields for a record."""
        return {"instance": self.name, "passages": self.passages, "model": self.model, "n": self.n,
                "system_seed": self.system_seed}


@dataclass(frozen=True)
class Task:
    """One unit of measurement: ``key`` names it uniquely in a result, ``run()`` returns its records.

    ``parallel`` tasks (OMPL trials, each in its own process) may run
    ``jobs`` at a time; the others run one after another in this process.
    """

    key: str
    run: Callable[[], list[dict]]
    parallel: bool = False


STAT_KEYS = ("iterations", "sat_calls", "lp_calls", "clauses_learned", "verification_failures",
              "time_abstraction_s", "time_automaton_s", "time_sat_s", "time_lp_s", "time_verify_s", "time_total_s")


def plan_record(result, *, wall_s: float, timeout: float) -> dict:
    """The numbers of one :class:`~ltlplan.planner.Plan` for a record.

    ``horizon`` is the plan's bound K; ``steps`` the number of inputs of the
    returned trajectory (K for a plan); ``timed_out`` says an ``unknown`` came
    from the time limit (the planner stops at its first check past it).
    """
    s = result.stats.as_dict()
    rec = {"status": result.status.value, "horizon": int(result.horizon), "loop": result.loop,
           "steps": int(len(result.inputs)) if result.status == "sat" else None,
           "cells_in_abstraction": s.get("cells"), "wall_s": wall_s, "timeout_s": timeout,
           "timed_out": result.status == "unknown" and s.get("time_total_s", wall_s) >= timeout, "error": None}
    rec.update({k: s.get(k) for k in STAT_KEYS})
    return rec


def error_record(exc: BaseException, *, wall_s: float, timeout: float) -> dict:
    """A record for a run that raised: status ``"error"`` and the message."""
    rec = {"status": "error", "horizon": None, "loop": None, "steps": None, "cells_in_abstraction": None,
           "wall_s": wall_s, "timeout_s": timeout, "timed_out": False, "error": f"{type(exc).__name__}: {exc}"}
    rec.update({k: None for k in STAT_KEYS})
    return rec


_HEADER = re.compile(r"^\s*#\s*(world|expect)\s*:\s*(\S+)\s*$")


def spec_headers(text: str) -> dict[str, str]:
    """The ``# world: ...`` and ``# expect: ...`` header lines of a spec file."""
    out = {}
    for line in text.splitlines():
        m = _HEADER.match(line)
        if m and m.group(1) not in out:
            out[m.group(1)] = m.group(2)
    return out


def resolve_world(spec_path: Path, name: str) -> Path | None:
    """The world file a spec header names: relative to the spec's directory, else to its parent."""
    for base in (spec_path.parent, spec_path.parent.parent):
        p = base / name
        if p.is_file():
            return p
    return None


def package_version(dist: str) -> str | None:
    try:
        return metadata.version(dist)
    except metadata.PackageNotFoundError:
        return None


def ompl_status() -> dict:
    """Whether OMPL is importable, its version, and the planners its bindings can build (with the reason if not)."""
    from benchmarks.peers import PLANNERS, available_planners

    try:
        importlib.import_module("ompl")
    except ImportError as exc:
        return {"available": False, "planners": [], "missing": list(PLANNERS), "note": f"ompl is not importable: {exc}"}
    have = list(available_planners())
    missing = [p for p in PLANNERS if p not in have]
    note = (f"the installed bindings cannot construct {', '.join(missing)}" if missing else "")
    return {"available": True, "planners": have, "missing": missing, "note": note, "version": package_version("ompl")}


def save_results(results: dict, path: str | os.PathLike) -> None:
    """Write a result as JSON (non-finite floats as null)."""
    with open(path, "w", encoding="utf-8") as fh:
        json.dump(_finite(results), fh, indent=1)
        fh.write("\n")


def load_results(path: str | os.PathLike) -> dict:
    """Read a result written by :func:`save_results`."""
    with open(path, encoding="utf-8") as fh:
        data = json.load(fh)
    if not isinstance(data, dict) or not isinstance(data.get("records"), list):
        raise JsonInputError("not a benchmark result (expected an object with a 'records' list)", source=str(path))
    return data


def _finite(x):
    if isinstance(x, float) and not math.isfinite(x):
        return None
    if isinstance(x, dict):
        return {k: _finite(v) for k, v in x.items()}
    if isinstance(x, (list, tuple)):
        return [_finite(v) for v in x]
    if isinstance(x, np.generic):
        return _finite(x.item())
    return x


def records(results: dict, section: str) -> list[dict]:
    """The records of one section."""
    return [r for r in results["records"] if r.get("section") == section]


def merge_results(old: dict, new: dict) -> dict:
    """``new`` with the sections it did not run taken from ``old`` (to rerun some sections of a result).

    ``meta["provenance"]`` keeps, per section, the command, start time and
    commit of the run that measured it; the configuration is ``new``'s for the
    sections it ran and ``old``'s for the others (``config["kept_from_earlier"]``).
    """
    ran = set(new["config"].get("sections", SECTIONS))
    kept = [r for r in old["records"] if r.get("section") not in ran]
    kept_sections = sorted({r.get("section") for r in kept} | (set(old["meta"].get("provenance", {})) - ran))
    old_stamp = {"command": old["meta"].get("command"), "started": old["meta"].get("started"), "git": old["meta"].get("git")}
    old_prov = old["meta"].get("provenance", {})
    meta = dict(new["meta"])
    meta["provenance"] = {**{k: old_prov.get(k, old_stamp) for k in kept_sections}, **new["meta"].get("provenance", {})}
    meta["section_durations_s"] = {**{k: v for k, v in old["meta"].get("section_durations_s", {}).items() if k in kept_sections},
                                   **new["meta"].get("section_durations_s", {})}
    if "peers" not in ran and "ompl" in old["meta"]:
        meta["ompl"] = old["meta"]["ompl"]
    config = dict(new["config"])
    config["kept_from_earlier"] = {"sections": kept_sections, "config": old.get("config", {})}
    return {"meta": meta, "config": config, "records": kept + new["records"]}
