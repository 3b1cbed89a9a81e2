"""The push schedule: pushes merged into sorted breakpoints, bounded (issue 13); the
walker's observer of pushes."""

from __future__ import annotations

import numpy as np
import pytest

from threelp import GaitParameters, Walker
from threelp.errors import ParameterError
from threelp.pushes import MAX_BREAKPOINTS, PushSchedule


def test_schedule_is_the_sum_of_its_pushes() -> None:
    rng = np.random.default_rng(3)
    s = PushSchedule()
    pushes = []
    for _ in range(40):
        a = float(rng.uniform(0, 5))
        p = (tuple(rng.uniform(-50, 50, 2)), a, a + float(rng.uniform(0.01, 1.0)))
        pushes.append(p)
        s.add(*p)
    for t in rng.uniform(-1, 7, 500):
        direct = sum((np.array(f) for f, a, b in pushes if a <= t < b), np.zeros(2))
        assert np.allclose(s.force(t), direct, atol=1e-9)
        assert s.acting(t) == bool(np.any(np.abs(direct) > 1e-9))
    # the next change is the next start or end after t
    edges = sorted({v for _, a, b in pushes for v in (a, b)})
    assert s.next_change(2.5) == min(e for e in edges if e > 2.5)


def test_equal_neighbours_merge_and_zero_pushes_add_nothing() -> None:
    s = PushSchedule()
    s.add((10.0, 0.0), 0.0, 1.0)
    s.add((10.0, 0.0), 1.0, 2.0)  # continues the first: one window
    assert len(s) == 2 and len(s.windows(0.0)) == 1
    for k in range(20_000):
        s.add((0.0, 0.0), 0.001 * k, 0.001 * k + 0.5)
    assert len(s) == 2


def test_twenty_thousand_pushes_stay_bounded() -> None:
    """20,000 clicks at distinct times: the walker refuses what exceeds the bound with a
    ParameterError and walks on; the schedule never holds more than MAX_BREAKPOINTS."""
    w = Walker.from_parameters(GaitParameters())
    refused = 0
    for k in range(20_000):
        try:
            w.push((0.01, 0.0), 0.3, start=(k % 997) * 1e-3)
        except ParameterError as err:
            assert err.name == "pushes"
            refused += 1
        if k % 2000 == 0:
            w.advance(1 / 60)
    assert refused > 0
    assert len(w.pushes) < MAX_BREAKPOINTS
    for _ in range(240):
        w.advance(1 / 60)
    assert not w.fallen and len(w.pushes) == 0  # all over: the schedule emptied


def test_pushes_and_prune() -> None:
    s = PushSchedule()
    s.add((1.0, 2.0), 0.5, 1.5)
    s.add((1.0, 0.0), 1.0, 3.0)
    s.prune(2.0)
    assert np.allclose(s.force(2.5), [1.0, 0.0]) and np.allclose(s.force(3.5), 0.0)
    assert [(p.start, p.end) for p in s.windows(2.0)] == [(1.5, 3.0)]
    w = Walker.from_parameters(GaitParameters())
    with pytest.raises(ParameterError):
        w.push((1.0, 2.0, 3.0), 0.2)
    w.push((1.5 * w.model.weight, 0.0), 0.5)
    with pytest.raises(ParameterError, match="together"):  # 3 weights together: refused
        w.push((1.5 * w.model.weight, 0.0), 0.5, start=0.2)
    assert np.allclose(w.push_force(0.3), [1.5 * w.model.weight, 0.0])  # nothing added


def test_the_observer_sees_a_push_while_it_acts_and_lets_go_after() -> None:
    """``Walker.sees_push``: the disturbance observer infers the push from the state (it
    never reads the force), so it sees it from the frame after it starts until a frame or
    two after it ends; an unpushed walk is never seen pushed."""
    w = Walker.from_parameters(GaitParameters())
    seen = []
    for _ in range(60):
        w.advance(1 / 60)
        seen.append(w.sees_push)
    assert not any(seen)
    w.push((0.0, 0.15 * w.model.weight), 0.2)
    seen = []
    for _ in range(30):
        w.advance(1 / 60)
        seen.append(w.sees_push)
    on = [i for i, s in enumerate(seen) if s]
    assert on[0] <= 1 and 12 <= on[-1] <= 16 and on == list(range(on[0], on[-1] + 1)), on
