"""Wrenches along 3LP flows: Newton's and Euler's laws for the whole body checked against
finite differences of the closed-form flow, load transfer, phase-switch continuity."""

from __future__ import annotations

import math

import numpy as np
import pytest

import threelp
from threelp.flow import stride_flow
from threelp.symmetry import T
from threelp.walker import Walker
from threelp.wrenches import (
    convention,
    gait_wrenches,
    leg_cycle,
    phase_wrenches,
    snapshot_wrenches,
    stride_wrenches,
)


def _momenta(model: threelp.Model, Q: np.ndarray, d: float) -> tuple[np.ndarray, np.ndarray]:
    """Total linear and angular momentum (about the slope-frame origin) of a state,
    computed from positions and velocities only (independent of the wrench code)."""
    b = model.body
    rho, H = b.h2 / b.h1, model.pelvis_height
    x1 = np.array([Q[2], Q[3], H])
    side = np.array([0.0, 0.5 * b.pelvis_width * d, 0.0])
    x2, x3 = x1 + side, x1 - side
    X2, X3 = np.array([Q[0], Q[1], 0.0]), np.array([Q[4], Q[5], 0.0])
    a = model.torso_angle + model.slope
    y1 = x1 + b.h3 * np.array([math.sin(a), 0.0, math.cos(a)])
    y2, y3 = (1 - rho) * x2 + rho * X2, (1 - rho) * x3 + rho * X3
    v1 = np.array([Q[8], Q[9], 0.0])
    vX2, vX3 = np.array([Q[6], Q[7], 0.0]), np.array([Q[10], Q[11], 0.0])
    v2, v3 = (1 - rho) * v1 + rho * vX2, (1 - rho) * v1 + rho * vX3
    P = b.m1 * v1 + b.m2 * (v2 + v3)
    L = b.m1 * np.cross(y1, v1) + b.m2 * (np.cross(y2, v2) + np.cross(y3, v3))
    for x, X, vX in ((x2, X2, vX2), (x3, X3, vX3)):  # thin legs: I u x du/dt
        L = L + b.leg_inertia * np.cross(x - X, v1 - vX) / H**2
    return P, L


def _world_models() -> list[threelp.Model]:
    adult = threelp.Body.ijrr_adult()
    human = threelp.Body.human(70.0, 1.7)
    return [
        threelp.Model(adult),
        threelp.Model(human),
        threelp.Model(human, slope=math.radians(6), torso_angle=math.radians(10),
                      drag=25.0),
        threelp.Model(threelp.Body.human(40.0, 1.3), slope=math.radians(-8), gravity=5.0,
                      push_height=0.3),
    ]


@pytest.mark.parametrize("model", _world_models())
def test_newton_euler_whole_body_matches_flow_momenta(model: threelp.Model) -> None:
    """sum F_ext = dP/dt and sum M_ext = dL/dt (all three axes, incl. transversal), with
    the rates taken by central differences of the closed-form flow."""
    g = threelp.periodic_gait(model, speed=1.1, step_frequency=1.8, ds_fraction=0.2)
    R = g.R.copy()
    R[8:12] = [20.0, -12.0, 4.0, -3.0]  # a push and torso moment: W enters everything
    R[0:8] += np.array([3.0, -2.0, 5.0, 1.0, -4.0, 2.0, -3.0, 1.5])  # off-orbit inputs
    ts = np.concatenate([np.linspace(1e-3, g.t_ds - 1e-3, 7),
                         np.linspace(g.t_ds + 1e-3, g.t_stride - 1e-3, 13)])
    w = stride_wrenches(model, g.Q0, R, g.t_ds, g.t_ss, ts)
    flow = stride_flow(model, g.t_ds, g.t_ss)
    y = np.concatenate([g.Q0, R, [1.0]])
    h = 1e-6
    F_ext, M_ext = w.external_force(), w.external_moment()
    scale_F = model.weight
    scale_M = model.weight * model.body.h1
    for j, t in enumerate(ts):
        Pp, Lp = _momenta(model, flow.map(t + h) @ y, R[12])
        Pm, Lm = _momenta(model, flow.map(t - h) @ y, R[12])
        np.testing.assert_allclose(F_ext[j], (Pp - Pm) / (2 * h), atol=1e-7 * scale_F)
        np.testing.assert_allclose(M_ext[j], (Lp - Lm) / (2 * h), atol=1e-7 * scale_M)


@pytest.mark.parametrize("model", _world_models())
def test_vertical_grfs_carry_the_normal_load(model: threelp.Model) -> None:
    g = threelp.periodic_gait(model, speed=1.0, step_frequency=1.7, ds_fraction=0.25)
    w = gait_wrenches(g, n=101)
    total = w.grf_stance[:, 2] + w.grf_swing[:, 2]
    np.testing.assert_allclose(total, model.body.mass * model.gravity * math.cos(model.slope),
                               rtol=1e-12)
    # world frame: ground reaction + torso force balance weight and inertia along z only
    assert np.all(w.grf_swing[~w.double] == 0.0)


def test_double_support_load_transfer_is_linear(human: threelp.Model) -> None:
    g = threelp.periodic_gait(human, speed=1.3, step_frequency=1.9, ds_fraction=0.3)
    ts = np.linspace(0.0, g.t_ds * (1 - 1e-9), 41)
    w = gait_wrenches(g, ts)
    N = human.normal_load
    np.testing.assert_allclose(w.grf_stance[:, 2], N * ts / g.t_ds, rtol=1e-9, atol=1e-9 * N)
    np.testing.assert_allclose(w.grf_swing[:, 2], N * (1 - ts / g.t_ds), rtol=1e-9,
                               atol=1e-9 * N)
    # second differences of an affine function vanish
    assert np.max(np.abs(np.diff(w.grf_stance[:, 2], 2))) < 1e-9 * N


def _switches(model: threelp.Model, g: threelp.Gait):
    """Wrenches on both sides of the two phase switches (lift-off and heel strike)."""
    flow = stride_flow(model, g.t_ds, g.t_ss)
    y = np.concatenate([g.Q0, g.R, [1.0]])
    Qlo = flow.map(g.t_ds) @ y
    lo = (phase_wrenches(model, Qlo, g.R, "ds", 1.0), phase_wrenches(model, Qlo, g.R, "ss", 0.0))
    Qe = flow.map(g.t_stride) @ y
    Qn = T @ Qe
    Qn[6:8] = Qn[10:12] = 0.0
    Rn = g.R.copy()  # next stride: d flips, lateral inputs mirrored (symmetric gait)
    Rn[[1, 3, 5, 7, 9, 11]] *= -1.0
    Rn[12] = -g.R[12]
    hs = (phase_wrenches(model, Qe, g.R, "ss", 1.0), phase_wrenches(model, Qn, Rn, "ds", 0.0))
    return lo, hs


@pytest.mark.parametrize("speed,freq,ds", [(1.0, 1.7, 0.15), (1.6, 1.8, 0.2), (0.6, 1.3, 0.3)])
def test_continuity_at_phase_switches(human: threelp.Model, speed: float, freq: float,
                                      ds: float) -> None:
    """Continuous by the rules of eqs. (13)-(18): vertical loads, sagittal and lateral
    ankle torques of both feet, the hip of the leg that keeps swinging (lift-off: trailing
    leg into swing; heel strike: swing leg into leading stance).  Seed 000 Fig. 10 circles
    the rest: the switches jump where the feet's accelerations do (A/P GRFs, the
    stance-hip function, the torso moment, transversal moments); those jumps are asserted
    to stay below the magnitudes of the variables they sit on."""
    g = threelp.periodic_gait(human, speed=speed, step_frequency=freq, ds_fraction=ds)
    (lo_ds, lo_ss), (hs_ss, hs_ds) = _switches(human, g)
    W, tq = human.weight, human.weight * human.body.h1
    tight = dict(atol=1e-9 * tq, rtol=0)
    # lift-off: leg 2 leaves the ground and swings, leg 3 stays
    np.testing.assert_allclose(lo_ds.grf_stance[0, 2], lo_ss.grf_stance[0, 2], rtol=1e-12)
    assert lo_ds.grf_swing[0, 2] == pytest.approx(0.0, abs=1e-9 * W)
    np.testing.assert_allclose(lo_ds.ankle_stance[0, :2], lo_ss.ankle_stance[0, :2], **tight)
    np.testing.assert_allclose(lo_ds.ankle_swing[0, :2], 0.0, **tight)
    np.testing.assert_allclose(lo_ds.hip_swing[0, :2], lo_ss.hip_swing[0, :2], **tight)
    # heel strike: the frame keeps its axes, leg 3 (stance) becomes leg 2 (trailing)
    np.testing.assert_allclose(hs_ss.grf_stance[0, 2], hs_ds.grf_swing[0, 2], rtol=1e-12)
    np.testing.assert_allclose(hs_ds.grf_stance[0, 2], 0.0, atol=1e-9 * W)
    np.testing.assert_allclose(hs_ss.ankle_stance[0, :2], hs_ds.ankle_swing[0, :2], **tight)
    np.testing.assert_allclose(hs_ds.ankle_stance[0, :2], 0.0, **tight)
    np.testing.assert_allclose(hs_ss.hip_swing[0, :2], hs_ds.hip_stance[0, :2], **tight)
    # the documented jumps: smaller than the variables they sit on
    w = gait_wrenches(g, n=400)
    peak_hip = np.max(np.abs(convention(w.hip_stance)[:, :2]))
    jumps = {
        "stance hip (lift-off)": np.abs(lo_ss.hip_stance - lo_ds.hip_stance)[0, :2].max(),
        "trailing hip (heel strike)": np.abs(hs_ds.hip_swing - hs_ss.hip_stance)[0, :2].max(),
    }
    for name, jump in jumps.items():
        assert jump < 0.5 * peak_hip, (name, jump, peak_hip)
    ap_jump = abs(hs_ds.grf_stance[0, 0] - 0.0)
    assert ap_jump < 0.3 * W


def test_cop_follows_the_ankle_rules(human: threelp.Model) -> None:
    """CoP = X + (-T_y, T_x) / F_z: the stance CoP starts at U_a / N and ends at
    (U_a + V_a) / N (sagittal); in double support both CoPs stay put (the ratio of two
    quantities vanishing together), including the unloading ends."""
    g = threelp.periodic_gait(human, speed=1.0, step_frequency=1.7, ds_fraction=0.2)
    N = human.normal_load
    w = gait_wrenches(g, np.array([0.0, 0.5 * g.t_ds, g.t_ds, g.t_stride]))
    rel = w.cop_stance - w.Q[:, 4:6]
    assert rel[2, 0] == pytest.approx(g.R[2] / N, abs=1e-12)
    assert rel[3, 0] == pytest.approx((g.R[2] + g.R[6]) / N, abs=1e-12)
    assert np.all(np.isfinite(w.cop_stance[:2]))
    np.testing.assert_allclose(rel[0], rel[1], atol=1e-9)
    trail = w.cop_swing - w.Q[:, 0:2]
    np.testing.assert_allclose(trail[0, 0], (g.R[2] + g.R[6]) / N, atol=1e-9)
    assert np.all(np.isnan(w.cop_swing[2:]))


def test_transversal_moments_need_the_pelvis(human: threelp.Model) -> None:
    """Transversal torques keep the torso straight against the swinging leg (seed 000,
    "Transversal rotation torques"): present for a human pelvis and wide steps, and
    (nearly) gone with no pelvis width and no step width, when every lever arm about the
    vertical axis shrinks to the lateral motion."""
    g = threelp.periodic_gait(human, speed=1.2, step_frequency=1.8, ds_fraction=0.15)
    w = gait_wrenches(g, n=200)
    assert np.max(np.abs(w.hip_stance[:, 2])) > 1.0  # [N m]: present
    narrow = human.with_(body=human.body.with_(pelvis_width=1e-6))
    gn = threelp.periodic_gait(narrow, speed=1.2, step_frequency=1.8, ds_fraction=0.15,
                               step_width=1e-6)
    wn = gait_wrenches(gn, n=200)
    assert np.max(np.abs(wn.hip_stance[:, 2])) < 1e-2 * np.max(np.abs(w.hip_stance[:, 2]))


def test_leg_cycle_is_fig10_shaped() -> None:
    """Eng & Winter's subjects (77.2 kg, 1.8 m, 1.6 m/s, 108 steps/min): the leg's vertical
    GRF is trapezoidal (zero in swing), the A/P GRF brakes then propels during stance, and
    the stance hip torque is extensor early and flexor late (seed 000, "Sagittal dynamics")."""
    m = threelp.Model(threelp.Body.human(77.2, 1.8))
    g = threelp.periodic_gait(m, speed=1.6, step_frequency=1.8, ds_fraction=0.2)
    c = leg_cycle(g, n=300)
    n = len(c.t) // 2
    assert np.all(c.grf[:n, 2] >= -1e-9) and np.all(c.grf[n:, 2] >= -1e-9)
    swing = (c.t > g.t_stride + g.t_ds + 1e-9)
    assert np.all(c.grf[swing, 2] == 0.0)
    assert c.grf[:n, 2].max() == pytest.approx(m.normal_load)
    stance = c.t <= g.t_stride + g.t_ds  # heel strike to toe-off
    T_st = g.t_stride + g.t_ds
    early, late = stance & (c.t < 0.25 * T_st), stance & (c.t > 0.75 * T_st)
    assert c.grf[early, 0].mean() < 0 < c.grf[late, 0].mean()  # braking, then propulsion
    assert c.hip[early, 0].mean() * c.hip[late, 0].mean() < 0


def test_snapshot_wrenches_world_frame() -> None:
    m = threelp.Model(threelp.Body.human(70.0, 1.7), slope=math.radians(5))
    g = threelp.periodic_gait(m, speed=1.0, step_frequency=1.7, ds_fraction=0.2)
    walker = Walker(m, g)
    for dt in (0.3 * g.t_ds, 0.5 * g.t_ss, 0.6 * g.t_stride):
        walker.advance(dt)
        snap = walker.snapshot()
        out = snapshot_wrenches(snap)
        for key in ("grf_stance", "grf_swing", "cop_stance", "cop_swing", "hip_torque",
                    "ankle_torque"):
            assert out[key].shape == (3,) and np.all(np.isfinite(out[key])), key
        vertical = out["grf_stance"] + out["grf_swing"]
        # world z of the ground reaction: normal load cos + tangential force sin
        assert vertical[2] > 0.8 * m.weight
        # exact inputs: the same as the stride evaluation
        ref = snapshot_wrenches(snap, model=m, R=walker._inputs())
        if snap.phase == "single":
            np.testing.assert_allclose(out["grf_stance"], ref["grf_stance"], atol=1e-9)
        assert np.isclose(out["cop_stance"][2], out["cop_stance"][0] * math.tan(m.slope))
