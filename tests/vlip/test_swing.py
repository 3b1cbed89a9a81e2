"""Swing-foot virtual constraints, eqs. (32)–(34), and the cheap CoM path for drawing."""

from __future__ import annotations

import numpy as np
import pytest

from threelp.vlip import SwingFoot, lip_flow, periodic_orbit, simulate

z0 = 0.7


@pytest.mark.parametrize(("C", "T", "a"), [(1.1, 0.7, 0.0), (1.1, 0.7, 0.02), (1.8, 0.5, 0.05)])
def test_swing_foot_leaves_and_lands_with_zero_velocity(C, T, a):
    o = periodic_orbit(C, T, a, z0)
    sw = SwingFoot.of_orbit(o, height=0.06)
    path = o.path
    s = path.sample(401)
    Xs, Ys, zs = sw.position(s.X, s.Y)
    # previous foothold -> next foothold, eq. (33) boundary values
    assert (Xs[0], Ys[0], zs[0]) == pytest.approx((-1.0, 1.0, 0.0), abs=1e-9)
    assert (Xs[-1], Ys[-1], zs[-1]) == pytest.approx((1.0, 1.0, 0.0), abs=1e-7)
    assert np.all(zs[1:-1] > 0.0) and zs.max() == pytest.approx(0.06, rel=0.1)
    # velocities by differentiating along the path: the foot leaves the ground at rest and
    # lands with zero horizontal velocity (nu_X, nu_Y) moving down (eq. 4: zdot_s < 0)
    dt = 1e-6
    v = []
    for t0, t1 in ((0.0, dt), (o.T - dt, o.T)):
        q = path.at([t0, t1])
        p = np.array(sw.position(q.X, q.Y))  # (3, 2)
        v.append((p[:, 1] - p[:, 0]) / dt)
    assert np.abs(v[0]).max() < 1e-3 and np.abs(v[1][:2]).max() < 1e-3
    assert v[1][2] < -0.1
    # the P polynomials are needed: without them the foot would jump at the start
    assert abs(sw.P(o.X0)[0]) == pytest.approx(1.0)


def test_swing_foot_leaves_the_actual_previous_foothold_after_a_perturbed_step():
    """Off the orbit the previous foothold is at (-(X-' - X0), Y-' + Y0) of the new frame
    (eqs. 26, 32): the foot leaves it at rest and still lands at (X- - X0, Y- + Y0)."""
    o = periodic_orbit(1.1, 0.7, 0.02, z0)
    sim = simulate(o, (0.1, 0.05), steps=2)
    start = (-(sim.X[0] - o.X0), sim.Y[0] + o.Y0)
    assert abs(start[0] + 1.0) > 1e-2  # (not the periodic foothold)
    Xd, Yd = sim.Xdot[0], -sim.Ydot[0]
    sw = SwingFoot.of_orbit(o, Xdot_plus=Xd, Ydot_plus=Yd, start=start)
    path = sim.paths[1]
    dt = 1e-6
    q = path.at([0.0, dt])
    p = np.array(sw.position(q.X, q.Y))
    assert (p[0, 0], p[1, 0], p[2, 0]) == pytest.approx((*start, 0.0), abs=1e-9)
    assert np.abs((p[:, 1] - p[:, 0]) / dt).max() < 1e-3  # leaves at rest
    end = np.array(sw.position(sim.X[1], sim.Y[1]))
    assert end == pytest.approx([sim.X[1] - o.X0, sim.Y[1] + o.Y0, 0.0], abs=1e-12)
    # the world foothold sequence agrees: the previous stance foot in the new frame
    prev = sim.footholds[0] - sim.footholds[1]
    assert prev == pytest.approx([0.3 * start[0], sim.lateral[1] * 0.15 * start[1]], abs=1e-12)


def test_polynomials_hand_over_smoothly():
    o = periodic_orbit(1.3, 0.6, 0.03, z0)
    sw = SwingFoot.of_orbit(o)
    e = 1e-4
    for X_join, comp in ((sw.X_l, 0), (sw.X_l, 1), (float(o.manifold.X_mid), 2)):
        P = [sw.P(X_join + k * e)[comp] for k in (-2, -1, 0, 1, 2)]
        assert np.abs(P).max() < 1e-10  # value, slope and curvature vanish at the junction


def test_simulated_footholds_follow_the_swing_constraint():
    o = periodic_orbit(1.1, 0.7, 0.02, z0)
    sim = simulate(o, (0.02, 0.01), steps=3, S=0.3, D=0.15)
    sw = SwingFoot.of_orbit(o)
    for k in range(3):
        Xs, Ys, zs = sw.position(sim.X[k], sim.Y[k])
        step = sim.footholds[k + 1] - sim.footholds[k]
        assert step == pytest.approx([0.3 * Xs, sim.lateral[k] * 0.15 * Ys], abs=1e-12)
        assert abs(zs) < 1e-12


def test_lip_path_is_the_closed_form():
    o = periodic_orbit(1.1, 0.7, 0.0, z0)
    s = o.path.sample(9)
    X, Y, Xd, Yd = lip_flow(o.X0, o.Y0, o.Xdot0, o.Ydot0, s.t, z0)
    assert np.abs(np.array([s.X, s.Y, s.Xdot, s.Ydot]) - np.array([X, Y, Xd, Yd])).max() < 1e-14


def test_vlip_path_interpolation_is_accurate_enough_to_draw():
    o = periodic_orbit(1.1, 0.7, 0.02, z0)
    s = o.path.sample(50)
    ref = simulate(o, (0.0, 0.0), steps=1).paths[0]
    n = ref.nodes()
    # the interpolated path passes through the integrator nodes and matches between them
    assert o.path.at(n.t).X == pytest.approx(n.X, abs=1e-9)
    assert s.t[-1] == pytest.approx(o.T, abs=1e-12)
    assert np.interp(n.X, s.X, s.Y) == pytest.approx(n.Y, abs=1e-4)
    assert s.metric(0.3, 0.15).shape == (50, 3)
