"""Re-timing a robot's loop to a longer period (planner/team_periods.py): the stretched cell sequence, and the
team verifier's time limit."""

from __future__ import annotations

import math
import time
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from ltlplan import plan
from ltlplan.errors import TimeLimitReached
from ltlplan.planner.team_periods import stretched
from ltlplan.planner.team_priorities import combine
from ltlplan.verify import verify_team_plan
from ltlplan.world import load_world


def _stays(seq):
    out = []
    for c in seq:
        if out and out[-1][0] == c:
            out[-1][1] += 1
        else:
            out.append([c, 1])
    return out


@settings(max_examples=200, deadline=None)
@given(st.lists(st.integers(0, 4), min_size=1, max_size=8), st.lists(st.integers(0, 4), min_size=1, max_size=12),
       st.integers(0, 20), st.booleans())
def test_a_stretched_loop_keeps_the_prefix_the_stays_and_their_order(prefix, body, extra, longest):
    cells = tuple(prefix + body + body[:1])
    loop, K = len(prefix), len(prefix) + len(body)
    period = len(body) + extra
    new = stretched(cells, loop, period, longest=longest)
    assert new[:loop] == cells[:loop] and len(new) - 1 - loop == period and new[-1] == cells[loop]
    old_stays, new_stays = _stays(cells[loop:K]), _stays(new[loop:-1])
    assert [c for c, _ in new_stays] == [c for c, _ in old_stays]  # the same cells in the same order
    grown = [b - a for (_, a), (_, b) in zip(old_stays, new_stays)]
    assert min(grown) >= 0 and sum(grown) == extra
    if longest:
        assert sum(1 for g in grown if g) <= 1
    else:  # in proportion to the stays' lengths, each within one step of its share
        assert all(abs(g - extra * n / len(body)) < 1 for g, (_, n) in zip(grown, old_stays))


def test_a_period_shorter_than_the_loop_is_refused():
    with pytest.raises(ValueError):
        stretched((0, 1, 2, 0), 0, 2)


def test_the_team_verifier_stops_at_its_deadline():
    world = load_world(Path(__file__).resolve().parent.parent / "specs" / "teams" / "patrols.json")
    own = {"alice": plan(world.view("alice"), "G F a & G F b", timeout=60),
           "bob": plan(world.view("bob"), "G F c & G F d", timeout=60)}
    team, why = combine(own, world, spec="G F alice.a", semantics="ltl", free_end=False)
    assert team is not None, why
    assert verify_team_plan(team, world, "G F alice.a").ok
    with pytest.raises(TimeLimitReached) as info:
        verify_team_plan(team, world, "G F alice.a", deadline=time.perf_counter() - 1.0)
    assert info.value.stage == "verification"
    assert math.lcm(*(p.horizon - p.loop for p in own.values())) == team.horizon - team.loop
