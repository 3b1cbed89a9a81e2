"""Planar leg IK: circle meeting, knee-target pitch, placement by foot pitch."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from character import leg
from threelp.body import Body

B = Body.human()
G = leg.LegGeometry(B.thigh_length, B.shank_length, B.ankle_height,
                    B.foot_length - B.heel_length, B.heel_length)
ANKLE = (G.neutral_angle - math.radians(15), G.neutral_angle + math.radians(30))
KT = G.knee_toe_range(ANKLE)


def test_circle_meet_lies_on_both_circles():
    for side in (-1.0, 1.0):
        x, y = leg.circle_meet(0.0, 0.0, 1.0, 1.2, 0.3, 0.7, side)
        assert math.hypot(x, y) == pytest.approx(1.0)
        assert math.hypot(x - 1.2, y - 0.3) == pytest.approx(0.7)
    # left of 1 -> 2 for side = +1
    x, y = leg.circle_meet(0.0, 0.0, 1.0, 1.0, 0.0, 1.0, 1.0)
    assert y > 0


def test_circle_meet_apart_stays_on_circle_one():
    x, y = leg.circle_meet(0.0, 0.0, 1.0, 5.0, 0.0, 1.0, 1.0)
    assert (x, y) == pytest.approx((1.0, 0.0))


def test_neutral_angle_is_a_vertical_shank_over_a_flat_foot():
    _ku, _kv, au, av, th_t, th_s, th_f = leg.place(G, -G.toe, B.h1, 0.0, 0.0)
    assert th_t == pytest.approx(0.0, abs=1e-6) and th_s == pytest.approx(0.0, abs=1e-6)
    assert th_f == 0.0
    assert (au, av) == pytest.approx((-G.toe, G.ankle_height))


@given(st.floats(-0.5, 0.5), st.floats(0.45, 0.95), st.floats(0.0, 0.8))
def test_place_keeps_lengths_toe_and_heel_rule(hu, hv, pitch):
    ku, kv, au, av, th_t, th_s, th_f = leg.place(G, hu, hv, 0.0, pitch)
    assert math.hypot(ku - hu, kv - hv) == pytest.approx(G.thigh, abs=1e-12)
    assert math.hypot(au - ku, av - kv) == pytest.approx(G.shank, abs=1e-12)
    assert th_f >= 0.0  # heel never below the toe
    assert th_s - th_t >= -1e-9  # no hyperextension
    reach = math.hypot(hu, hv) <= G.thigh + G.shank + G.lever - 1e-9
    if reach:  # the toe is where it was asked to be
        c, s = math.cos(th_f), math.sin(th_f)
        toe = (au + G.toe * c - G.ankle_height * s, av - G.toe * s - G.ankle_height * c)
        assert toe == pytest.approx((0.0, 0.0), abs=1e-9)


@given(st.floats(-0.5, 0.5), st.floats(0.5, 0.95), st.floats(-1.0, 1.0))
def test_target_pitch_is_finite(hu, hv, du):
    th = leg.target_pitch(G, hu, hv, 0.0, du, -1.0, KT)
    assert math.isfinite(th)


def test_knee_toe_range_inside_the_papers_limits():
    lo, hi = G.knee_toe_range(leg.KNEE_TOE_ANGLE)
    assert lo < KT[0] < KT[1] < hi


def test_knee_pitch_gives_the_knee():
    th = leg.knee_pitch(G, 0.3, 0.82, 0.0, math.radians(20))
    _ku, _kv, _au, _av, th_t, th_s, _th_f = leg.place(G, 0.3, 0.82, 0.0, th)
    assert math.degrees(th_s - th_t) == pytest.approx(20.0, abs=1e-6)
