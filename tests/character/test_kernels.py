"""The scalar building blocks of a pose, written out in floats for speed, against
independent computations: scipy's rotations and numpy's matrix products for the frames,
the rigid hindfoot for the rolling foot, the law of cosines for the legs, and the
residual of the rolling foot's root-find."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from scipy.spatial.transform import Rotation

from character.chain import chain_frames, two_link, two_link_frames
from character.cycle import leg_cycles
from character.foot import FootGeometry, ankle_at, roll
from character.legs import contact_leg, geometry
from character.pelvis_motion import pelvis_orientation
from character.rolling import MAX_PITCH, roll_to
from character.style import Style
from character.vec import frame, moved, turn_y
from threelp.body import Body

ANGLE = st.floats(-math.pi, math.pi)
COORD = st.floats(-2.0, 2.0)
PITCH = st.floats(-0.5 * MAX_PITCH, MAX_PITCH)
G = geometry(Body.human(70, 1.7))


def _approx(x: float):
    return pytest.approx(x, abs=1e-12)


def _mat(m) -> np.ndarray:
    return np.array(m, dtype=float).reshape(3, 3)


@given(ANGLE, ANGLE, ANGLE)
def test_pelvis_orientation_is_the_cardan_sequence(tilt, obliquity, rotation):
    """``Ry(tilt) Rx(-obliquity) Rz(rotation)`` (intrinsic Y-X-Z), as scipy builds it."""
    ref = Rotation.from_euler("YXZ", [tilt, -obliquity, rotation]).as_matrix()
    np.testing.assert_allclose(_mat(pelvis_orientation(tilt, obliquity, rotation)), ref,
                               atol=1e-12)


@given(ANGLE, ANGLE, ANGLE, ANGLE, st.tuples(COORD, COORD, COORD),
       st.tuples(COORD, COORD, COORD))
def test_turn_y_and_moved_are_the_matrix_products(a, b, c, turn, p, v):
    R = Rotation.from_euler("ZXY", [a, b, c]).as_matrix()
    m = tuple(R.ravel())
    np.testing.assert_allclose(_mat(turn_y(m, turn)),
                               R @ Rotation.from_euler("y", turn).as_matrix(), atol=1e-12)
    np.testing.assert_allclose(moved(p, m, v), np.asarray(p) + R @ np.asarray(v), atol=1e-12)


@given(st.tuples(COORD, COORD, COORD), st.tuples(COORD, COORD, COORD))
def test_frame_is_the_gram_schmidt_frame(z, hint):
    """Orthonormal and right-handed, z along ``z``, y the unit rejection of ``hint``."""
    z, hint = np.asarray(z), np.asarray(hint)
    if np.linalg.norm(z) < 1e-3:
        return
    zu = z / np.linalg.norm(z)
    y = hint - (hint @ zu) * zu
    if np.linalg.norm(y) < 1e-3:
        return
    R = _mat(frame(tuple(z), tuple(hint)))
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
    assert np.linalg.det(R) > 0.0
    np.testing.assert_allclose(R[:, 2], zu, atol=1e-12)
    np.testing.assert_allclose(R[:, 1], y / np.linalg.norm(y), atol=1e-12)


@given(PITCH)
def test_the_rolled_foot_is_rigid_and_ankle_at_is_its_ankle(pitch):
    """The hindfoot (heel, ankle, ball) keeps its shape at every pitch, the heel stays put
    toes up and the toe tip heel up; ``ankle_at`` is the rolled foot's ankle."""
    g: FootGeometry = G.foot
    r = roll(g, pitch)
    assert ankle_at(g, pitch) == r.ankle
    heel, ankle, ball, toe = (np.asarray(p) for p in (r.heel, r.ankle, r.mtp, r.toe))
    assert np.linalg.norm(ankle - heel) == _approx(math.hypot(g.heel, g.ankle_height))
    assert np.linalg.norm(ankle - ball) == _approx(
        math.hypot(g.length - g.toes - g.heel, g.ankle_height))
    assert np.linalg.norm(ball - heel) == _approx(g.length - g.toes)
    assert np.linalg.norm(toe - ball) == _approx(g.toes)
    if pitch < 0.0:
        np.testing.assert_allclose(heel, 0.0, atol=1e-15)
    else:
        np.testing.assert_allclose(toe, (g.length, 0.0), atol=1e-15)


@given(st.tuples(COORD, COORD, COORD), st.floats(0.2, 0.89), st.floats(-1.0, 1.0))
def test_two_link_knee_by_the_law_of_cosines(end, reach, lean):
    """The knee is a thigh from the hip and a shank from the ankle, on the bend side, at
    the angle the law of cosines gives; an ankle out of reach is pulled in."""
    hip = np.zeros(3)
    d = np.asarray(end)
    if np.linalg.norm(d) < 1e-3:
        return
    ankle = reach * d / np.linalg.norm(d)
    bend = np.array([1.0, lean, 0.3])
    knee, reached = (np.asarray(p) for p in two_link(tuple(hip), tuple(ankle), G.thigh,
                                                      G.shank, tuple(bend)))
    assert np.linalg.norm(knee - hip) == _approx(G.thigh)
    assert np.linalg.norm(reached - knee) == _approx(G.shank)
    n = np.linalg.norm(reached)
    lo, hi = abs(G.thigh - G.shank), G.thigh + G.shank
    assert lo - 1e-9 <= n <= hi + 1e-9
    if lo + 1e-6 < reach < hi - 1e-6:
        np.testing.assert_allclose(reached, ankle, atol=1e-12)
    cos_hip = (G.thigh ** 2 + n ** 2 - G.shank ** 2) / (2 * G.thigh * n)
    u = reached / n
    assert knee @ u / G.thigh == _approx(cos_hip)
    off = knee - (knee @ u) * u  # the knee's offset from the hip-ankle line
    b = bend - (bend @ u) * u
    if np.linalg.norm(b) > 1e-6 and np.linalg.norm(off) > 1e-6:
        assert off @ b > 0.0  # on the bend side
        assert abs(np.cross(u, b) @ off) < 1e-9  # in the plane of the line and the bend


@given(PITCH, st.floats(0.6, 1.5), st.floats(-0.6, 0.6), st.floats(0.45, 0.9),
       st.floats(0.0, 1.0), st.booleans())
def test_the_rolling_foot_reaches_the_distance_it_is_asked_for(target, elevation, side,
                                                               dist, u, beyond):
    """``roll_to``: where some pitch of the rocker (ball, heel up; or heel, toes up) puts
    the ankle at the asked distance from the hip, the foot it returns does, to 1e-9 m
    (the residual, measured on the ankle point with numpy); where none does, it returns
    the end of the range nearest to it.  The hip is placed ``dist`` from the ankle of
    the foot at pitch ``target`` (so that pitch reaches), or farther (``beyond``)."""
    cyc = leg_cycles(u * 0.6, 0.1, 0.5)[0]
    hip_at = ((0.0, 0.0, 0.89), 0.0, (0.0, -0.09, 0.0))
    leg = contact_leg("right", cyc, (0.0, -0.1), G, Style.of(1.0), hip_at)
    ankle = np.asarray(leg.place.point(roll(G.foot, target).ankle))
    fwd = np.asarray(leg.place.forward)
    up = np.array([0.0, 0.0, 1.0])
    direction = math.cos(elevation) * fwd + math.sin(elevation) * up + side * np.cross(up, fwd)
    hip = tuple(ankle + (dist * (1.6 if beyond else 1.0)) * direction / np.linalg.norm(direction))
    foot = roll_to(leg.place, G.foot, hip, dist, target)

    def gap(p: float) -> float:
        a = leg.place.point(roll(G.foot, p).ankle)
        return float(np.linalg.norm(np.subtract(a, hip))) - dist

    lo, hi = (0.0, MAX_PITCH) if target >= 0.0 else (-0.5 * MAX_PITCH, 0.0)
    assert lo <= foot.pitch <= hi
    gaps = np.array([gap(p) for p in np.linspace(lo, hi, 400)])
    if not beyond or gaps.min() < 0.0 < gaps.max():
        assert abs(gap(foot.pitch)) < 1e-9
    else:
        assert foot.pitch == (lo if abs(gaps[0]) < abs(gaps[-1]) else hi)


@given(st.tuples(COORD, COORD, COORD), st.floats(0.2, 0.95), st.floats(-1.0, 1.0),
       st.floats(-1.0, 1.0))
def test_two_link_frames_are_the_frames_of_the_chain(end, reach, lean, up):
    """The fused solve gives the joints of ``two_link`` and right-handed orthonormal
    frames, z along each segment (distal to proximal), y the hinge: at right angles to
    both segments, on the side of ``bend x (ankle - hip)``; where the bend is well away
    from the chain, the ``chain_frames`` (Gram-Schmidt) of the joints."""
    d = np.asarray(end)
    if np.linalg.norm(d) < 1e-3:
        return
    hip = (0.1, -0.2, 0.9)
    ankle = tuple(np.asarray(hip) + reach * d / np.linalg.norm(d))
    bend = (1.0, lean, up)
    knee, reached, R_thigh, R_shank = two_link_frames(hip, ankle, G.thigh, G.shank, bend)
    assert (knee, reached) == two_link(hip, ankle, G.thigh, G.shank, bend)
    u = np.subtract(reached, hip) / np.linalg.norm(np.subtract(reached, hip))
    b = np.asarray(bend) - (np.asarray(bend) @ u) * u
    refs = chain_frames(hip, knee, reached, bend)
    for R, ref, (p, q) in zip((R_thigh, R_shank), refs, ((hip, knee), (knee, reached)),
                              strict=True):
        M = _mat(R)
        np.testing.assert_allclose(M.T @ M, np.eye(3), atol=1e-12)
        assert np.linalg.det(M) > 0.0
        seg = np.subtract(p, q)
        np.testing.assert_allclose(M[:, 2], seg / np.linalg.norm(seg), atol=1e-12)
        assert abs(M[:, 1] @ np.subtract(knee, hip)) < 1e-12
        assert abs(M[:, 1] @ np.subtract(reached, hip)) < 1e-12
        if np.linalg.norm(b) > 1e-9:  # (a bend along the chain leaves the side open)
            assert M[:, 1] @ np.cross(b, u) > 0.0
        if np.linalg.norm(b) > 0.1:
            np.testing.assert_allclose(M, _mat(ref), atol=1e-12)
