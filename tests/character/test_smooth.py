"""Smoothness of the converted gait: no pops for an animator (C1 joint angles in time).

Every limit of the conversion (pelvis reach limits, knee-toe angle, heel off, landing)
used to be a hard ``min``/``max``/``clip``; each left a corner in a joint-angle curve
that shows as a pop.  Now they are soft (``character.smooth``).  The measure is the
angular acceleration, second differences over ``dt^2`` at 240 fps: a corner of slope
change ``s`` [deg/s] gives about ``s / dt`` there, so it grows with the frame rate, while
a C1 curve gives its true acceleration.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from character import ANGLES, smooth
from tests.character.helpers import HUMAN, check_pose, stride_poses
from threelp.walker import GaitParameters, Walker

FPS = 240.0


def _curves(params: GaitParameters):
    w = Walker.from_parameters(params)
    frames = stride_poses(w, 2 * w.gait.t_stride, fps=FPS)
    ang = np.array([[p.joint_angles[k] for k in ANGLES] for _, p in frames])
    z = np.array([p.pelvis_height for _, p in frames])
    return frames, ang, z


def _peak_acceleration(x: np.ndarray) -> float:
    return float(np.abs(np.diff(x, 2, axis=0)).max() * FPS * FPS)


@pytest.mark.parametrize("name, params", [("human", HUMAN), ("default", GaitParameters()),
                                          ("fast", GaitParameters(speed=1.5))])
def test_joint_angles_and_pelvis_have_no_corners(name, params):
    """Peak angular acceleration over two strides (all six angles) and peak pelvis
    vertical acceleration, 240 fps.

    Measured (70 kg, 1.7 m; "human" 1.3 m/s, 1.8 steps/s; "default" 1 m/s), all the
    clinical angles: the seed-001 conversion with hard clips 253,000 / 210,000 deg/s^2
    and 166 / 103 m/s^2, with soft limits 52,000 / 96,000 and 32 / 70; the human model
    112,000 / 116,000 deg/s^2 (the largest at the knees as the pelvis passes from one leg
    to the other around heel strike) and 61 / 26 m/s^2 (the pelvis starting to sink as
    the swinging leg reaches for its landing); "fast" (1.5 m/s) 118,000 and 71: its
    trailing foot leaves the ground rolled to 83 degrees, and the swing's soft pitch
    limit (``character.swing.swing_leg``) took 2.4 degrees and half its rate off at toe off
    (255,000 deg/s^2) before its soft band started above the toe-off pitch.  Bounds:
    130,000 deg/s^2 and 90 m/s^2.
    """
    _, ang, z = _curves(params)
    assert _peak_acceleration(ang) < 130_000.0, name
    assert _peak_acceleration(z) < 90.0, name


_EDGE = pytest.mark.xfail(strict=True, reason=(
    "the human model's feet change rocker abruptly where the 3LP walks backward, and reach "
    "far uphill: backward (the trailing knee now straight at toe off, as forward walking's "
    "loading response reversed) the ankle peaks at 510,000 deg/s^2 where the landing foot "
    "comes down from its ball and where the trailing foot leaves (927,000 at the knees "
    "before, the pelvis rising 9 mm in a frame); uphill the trailing foot rolls to -46 "
    "degrees plantarflexion to reach (174,000 deg/s^2 now that the leaving swing lets go "
    "of the pelvis gradually and its pitch leaves without a kink, 330,000 before)"))


@pytest.mark.parametrize("name, params", [
    pytest.param("backward", GaitParameters(speed=-0.8), marks=_EDGE),
    pytest.param("uphill", GaitParameters(slope=math.radians(10)), marks=_EDGE),
])
def test_backward_and_uphill_stay_finite_smooth_and_in_range(name, params):
    """Backward at 0.8 m/s and 10 degrees uphill: valid frames, joint angles within
    generous ranges (uphill flexes hip and knee more: measured hip -14..49, knee 4..82,
    ankle -35..27 deg; backward hip -29..34, knee 0..65, ankle -3..22), pelvis
    excursion under 9 cm (7.1 uphill), and no pops beyond 400,000 deg/s^2 (measured
    340,000 backward, where the foot lands behind the hip on a straight leg, and 220,000
    uphill; the hard clips gave 442,000 and 577,000)."""
    frames, ang, z = _curves(params)
    for s, p in frames:
        check_pose(s, p)
    assert np.all(np.isfinite(ang)) and np.all(np.isfinite(z))
    cols = {k: ang[:, i] for i, k in enumerate(ANGLES)}
    for side in ("left", "right"):
        h, k, a = (cols[f"{n}_{side}"] for n in ("hip_flexion", "knee_flexion",
                                                   "ankle_dorsiflexion"))
        assert -35.0 <= h.min() and h.max() <= 60.0, name
        assert -1e-6 <= k.min() and k.max() <= 90.0, name
        assert -36.0 <= a.min() and a.max() <= 36.0, name
    assert np.ptp(z) < 0.09, name
    assert _peak_acceleration(ang) < 400_000.0, name


def test_smooth_primitives():
    r = 0.1
    for a in np.linspace(-0.3, 0.3, 61):
        assert smooth.smin(a, 0.0, r) <= min(a, 0.0) + 1e-15
        assert smooth.smax(a, 0.0, r) >= max(a, 0.0) - 1e-15
    assert smooth.smin(0.5, 0.0, r) == 0.0 and smooth.smax(-0.5, 0.0, r) == 0.0
    xs = np.linspace(-2.0, 2.0, 4001)
    ys = np.array([smooth.saturate(x, -1.0, 1.0, 0.3) for x in xs])
    assert np.all(ys > -1.0) and np.all(ys < 1.0)
    assert np.all(np.diff(ys) >= 0.0)
    slope = np.diff(ys) / np.diff(xs)
    assert np.abs(np.diff(slope)).max() < 0.01  # C1: no jump in the slope
    assert smooth.saturate(0.5, -1.0, 1.0, 0.3) == 0.5
    h = 1e-6
    for f in (lambda x: smooth.smin(x, 0.0, r), lambda x: smooth.smax(x, 0.0, r)):
        for x0 in (-r, 0.0, r):  # the slope is continuous where the blend starts and ends
            assert (f(x0 + h) - f(x0)) / h == pytest.approx((f(x0) - f(x0 - h)) / h, abs=1e-4)


@pytest.mark.parametrize("frequency", [1.65, 1.7])
def test_a_slow_backward_walk_never_drops_the_pelvis(frequency):
    """Walking back slowly (-0.16 to -0.095 m/s, a slider passing through zero) the
    trailing foot can leave the ground just as its roll reaches the end of its range; the
    pitch rate it leaves with, taken over the last millisecond, was then up to 185 rad
    per unit stance progress (normal walks: at most about 10), the swing's ankle path
    overshot 0.3 m ahead and the pelvis dropped to the knees' floor (0.43 m) in 15 of
    these 28 walks.  Now the rate is bounded (``character.human.TOE_OFF_RATE``): the
    pelvis stays within 10 % of the hip height."""
    for speed in np.arange(-0.16, -0.094, 0.005):
        w = Walker.from_parameters(GaitParameters(speed=float(speed),
                                                  step_frequency=frequency))
        frames = stride_poses(w, 2 * w.gait.t_stride, fps=120)
        low = min(p.pelvis_height for _, p in frames)
        assert low > 0.9 * w.model.body.h1, (speed, low)


@pytest.mark.parametrize("speed", [-0.8, -1.5])
def test_walking_back_the_trailing_knee_does_not_hold_the_pelvis_down(speed):
    """Walking backward the trailing leg's last stance is forward walking's loading
    response reversed (Grasso et al. 1998, ``docs/papers.md``): its knee stays nearly
    straight to toe off.  Flexed toward swing as walking forward, it held the pelvis 1 cm
    below the leading leg's height until its reach let go at the end of double support:
    the pelvis rose 9 mm in a frame (716 and 948 m/s^2 at 240 fps) and both knees
    snapped (927,000 and 909,000 deg/s^2).  Measured now: 158 / 120 m/s^2; the knees
    430,000 / 303,000 deg/s^2, the rest the trailing knee at toe off (``test_pose``'s
    known pop walking backward)."""
    _, ang, z = _curves(GaitParameters(speed=speed))
    knees = [ANGLES.index(f"knee_flexion_{side}") for side in ("left", "right")]
    assert _peak_acceleration(z) < 300.0
    assert _peak_acceleration(ang[:, knees]) < 600_000.0


@pytest.mark.parametrize("name, params", [
    ("uphill 15 degrees", GaitParameters(slope=math.radians(15))),
    ("uphill 20 degrees", GaitParameters(slope=math.radians(20))),
    ("pulled back by 20 % of the weight", GaitParameters(drag=-0.2 * 70.0 * 9.81)),
])
def test_a_stretched_trailing_leg_lets_go_of_the_pelvis_without_a_jump(name, params):
    """Uphill, or against a drag, the trailing foot is far below and behind the pelvis
    at toe off, and its leg holds the pelvis down to the end of double support.  It used
    to let go over the last 4 % of stance, and the pelvis jumped 1.5-2 cm in two frames
    (1,435-2,312 m/s^2 at 240 fps, the knees 976,000-1,506,000 deg/s^2); now the leaving
    swing lets go over ``character.swing.LEAVE_SLACK`` of the swing from the reach it left
    the ground with (measured 271-439 m/s^2, 420,000-539,000 deg/s^2)."""
    _, ang, z = _curves(params)
    assert _peak_acceleration(z) < 600.0, name
    assert _peak_acceleration(ang) < 700_000.0, name


@pytest.mark.parametrize("name, params", [
    ("downhill 10 degrees", GaitParameters(slope=-math.radians(10.0))),
    ("downhill 20 degrees", GaitParameters(slope=-math.radians(20.0))),
    ("pushed on by 20 % of the weight", GaitParameters(drag=0.2 * 70.0 * 9.81)),
    ("torso leaning 50 degrees", GaitParameters(torso_angle=math.radians(50.0))),
    ("torso leaning 60 degrees", GaitParameters(torso_angle=math.radians(60.0))),
])
def test_the_pelvis_comes_down_for_a_far_landing_over_the_swing(name, params):
    """Where the landing foot is far below or ahead of the hip (downhill: ground a step
    times ``tan(slope)`` lower, 0.21 m at 20 degrees; a forward drag or a leaning torso:
    longer steps) the pelvis must come down for the landing leg to reach.  The landing
    leg used to start holding it at 58 % of the swing, and the pelvis dropped in the last
    sixth, the stance knee flexing 13 degrees in a frame at 240 fps (333,000 / 692,000 /
    645,000 / 424,000 / 523,000 deg/s^2, the pelvis 397 / 868 / 823 / 526 / 737 m/s^2);
    now from 30 % (``character.style.FREE``'s ``land_start``; downhill earlier still,
    ``DOWNHILL_LAND``): measured 173,000 / 250,000 / 271,000 / 190,000 / 208,000 and 72 /
    160 / 239 / 163 / 195.  Walks whose landing leg reaches without lowering the pelvis
    (level, 0.5-1.5 m/s) are unchanged."""
    _, ang, z = _curves(params)
    assert _peak_acceleration(z) < 300.0, name
    assert _peak_acceleration(ang) < 300_000.0, name


def test_without_double_support_the_trailing_foot_leaves_as_it_stood():
    """Without double support the trailing foot leaves the ground at the instant the
    other lands: its swing started from the template's toe-off pitch instead of the
    pitch its loaded foot had rolled to, a 19 degree step of the ankle in a frame (1.07 M
    deg/s^2 at 240 fps).  Now it starts from the contact posture an instant before
    (``character.human.NO_DS``): the ankles peak at 214,000, a kink where the swing's
    starting pitch rate counts the pelvis's motion but not the foot's roll (the known
    pop of the landing knee, ``test_pose``, is the rest)."""
    _, ang, _ = _curves(GaitParameters(ds_fraction=0.0))
    ankles = [ANGLES.index(f"ankle_dorsiflexion_{side}") for side in ("left", "right")]
    assert _peak_acceleration(ang[:, ankles]) < 300_000.0
