"""Nearest feasible settings: clamping with a reason."""

from __future__ import annotations

import pytest

from app.feasible import check, feasible, nearest_feasible
from app.settings import Settings
from threelp.errors import GaitError


def test_feasible_request_is_unchanged():
    res = nearest_feasible(Settings(), Settings(speed=1.2))
    assert res.settings == Settings(speed=1.2)
    assert res.message is None


def test_too_fast_is_clamped_to_the_limit_with_the_reason():
    with pytest.raises(GaitError):
        check(Settings(speed=2.0))
    res = nearest_feasible(Settings(), Settings(speed=2.0))
    v = res.settings.speed
    assert 1.3 < v < 2.0
    assert feasible(res.settings)
    assert not feasible(res.settings.with_(speed=round(v + 0.02, 2)))
    assert "speed" in res.message and "step length" in res.message


def test_backward_is_clamped_symmetrically():
    res = nearest_feasible(Settings(), Settings(speed=-2.0))
    assert -2.0 < res.settings.speed < -1.3
    assert res.message


def test_preset_change_keeps_the_preset_and_fixes_the_speed():
    cur = Settings(speed=1.4)
    assert feasible(cur)
    res = nearest_feasible(cur, cur.with_(preset="ijrr_kid", mass=30.0, height=1.0))
    assert res.settings.preset == "ijrr_kid"
    assert res.settings.speed < 1.4
    assert feasible(res.settings)
    assert "speed" in res.message


def test_out_of_range_value_is_clamped_to_its_range():
    res = nearest_feasible(Settings(), Settings(slope=45.0))
    assert res.settings.slope <= 20.0
    assert res.message


def test_scenarios_are_feasible_at_a_moderate_speed():
    for name in ("pseudo_passive", "long_double_support", "stage_walking", "cop_modulation",
                 "lip_like"):
        res = nearest_feasible(Settings(speed=0.8), Settings(speed=0.8, scenario=name))
        assert res.settings.scenario == name, res.message
