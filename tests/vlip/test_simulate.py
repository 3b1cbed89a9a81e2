"""Hybrid simulation from perturbed states (Figs. 5, 18–20)."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from threelp.errors import ParameterError
from threelp.vlip import (
    HeightConstraint,
    lambda_L,
    orbital_energies,
    periodic_orbit,
    return_map_eigenvalues,
    simulate,
    synchronization_measure,
)
from threelp.vlip.constraints import correction_slope
from threelp.vlip.pendulum import cartesian_dynamics

g, z0 = 9.81, 0.7


def reference_hybrid(orbit, dv, steps, S, D):
    """The hybrid system written out independently: Newton's law in time (solve_ivp, event
    on the ellipse after mid-step), support change of eqs. (26)-(27) with the (X0, Y0)-invariant
    foot placement of eq. (32), a fresh z_cor slope from each post-impact velocity."""
    m = orbit.manifold
    Xd, Yd, zd = orbit.Xdot0 + dv[0], orbit.Ydot0 + dv[1], orbit.zdot_switch
    foot, eps, out = np.zeros(2), 1.0, []
    for _ in range(steps):
        c = HeightConstraint(m, z0, orbit.a, float(correction_slope(m, orbit.a, Xd, Yd, zd)))

        def switch(t, y, c):
            return m.S_a(y[0], y[1]) if y[0] > m.X_mid else -1.0

        switch.terminal, switch.direction = True, 1
        sol = solve_ivp(cartesian_dynamics, (0, 5), [m.X0, m.Y0, Xd, Yd], args=(c,),
                        events=switch, method="DOP853", rtol=1e-12, atol=1e-13)
        (t,), (y,) = sol.t_events[0], sol.y_events[0]
        X, Y, Xdm, Ydm = y
        out.append((X, Y, Xdm, Ydm, t, *foot))
        foot = foot + np.array([S * (X - m.X0), eps * D * (Y + m.Y0)])
        eps = -eps
        Xd, Yd, zd = Xdm, -Ydm, float(c.zdot(X, Y, Xdm, Ydm))
    return np.array(out)


def test_lip_conserves_L_and_orbital_energies_within_every_step():
    """Eqs. (36)–(37): conserved along the integrator's own states to 1e-9 for a = 0."""
    sim = simulate(periodic_orbit(1.2, 0.6, 0.0, z0), (0.05, 0.03), steps=6)
    assert sim.fell is None and sim.steps == 6
    for path, L_end in zip(sim.paths, sim.L, strict=True):
        n = path.nodes()
        assert n.X.size >= 16
        L = synchronization_measure(n.X, n.Y, n.Xdot, n.Ydot, z0)
        Ex, Ey = orbital_energies(n.X, n.Y, n.Xdot, n.Ydot, z0)
        assert np.ptp(L) < 1e-9 and np.ptp(Ex) < 1e-9 and np.ptp(Ey) < 1e-9
        assert L[-1] == pytest.approx(L_end, abs=1e-12)
    assert np.ptp(sim.L) > 1e-3  # ... while it does change from step to step


@pytest.mark.parametrize(("C", "T", "a"), [(1.1, 0.7, 0.02), (1.6, 0.5, 0.04), (1.2, 0.6, 0.0)])
def test_hybrid_simulation_matches_an_independent_solve_ivp_implementation(C, T, a):
    o = periodic_orbit(C, T, a, z0)
    ref = reference_hybrid(o, (0.08, -0.05), 5, 0.35, 0.18)
    sim = simulate(o, (0.08, -0.05), steps=5, S=0.35, D=0.18)
    got = np.column_stack([sim.X, sim.Y, sim.Xdot, sim.Ydot, sim.duration, sim.footholds[:5]])
    assert np.abs(got - ref).max() < 1e-8
    assert np.abs(got[:, 2] - o.Xdot0).max() > 1e-3  # (the steps are off the orbit)


def test_vlip_does_not_conserve_L():
    sim = simulate(periodic_orbit(1.2, 0.6, 0.03, z0), (0.05, 0.03), steps=1)
    n = sim.paths[0].nodes()
    assert np.ptp(synchronization_measure(n.X, n.Y, n.Xdot, n.Ydot, z0)) > 1e-3


@pytest.mark.parametrize("a", [0.0, 0.02])
def test_unperturbed_start_stays_on_the_orbit(a):
    o = periodic_orbit(1.1, 0.7, a, z0)
    sim = simulate(o, (0.0, 0.0), steps=8)
    assert np.abs(sim.error).max() < 1e-9
    assert np.abs(sim.duration - o.T).max() < 1e-9
    # footholds one step length and width apart, alternating sides
    d = np.diff(sim.footholds, axis=0)
    assert np.allclose(d[:, 0], sim.S, atol=1e-9)
    assert np.allclose(np.abs(d[:, 1]), sim.D, atol=1e-9) and np.all(d[1:, 1] * d[:-1, 1] < 0)
    assert np.ptp(sim.kinetic_energy) < 1e-9


def test_vlip_converges_at_the_rate_of_the_largest_eigenvalue():
    """Self-stabilization (section IV-E): the error shrinks by delta per step asymptotically."""
    o = periodic_orbit(1.1, 0.7, 0.02, z0)
    delta = return_map_eigenvalues(o).spectral_radius
    sim = simulate(o, (0.01, 0.005), steps=40)
    e = np.linalg.norm(sim.error, axis=1)
    assert e[-1] < 0.1 * e[0]
    rate = (e[-1] / e[-11]) ** 0.1
    assert rate == pytest.approx(delta, abs=5e-3)


def test_fig5_lip_synchronizes_to_a_different_periodic_gait():
    """Fig. 5, C = 1.2 and 1.45 (inside eq. 45 for T = 0.6): L -> 0 and the motion converges
    to a periodic LIP motion (Xdot Ydot = -g/(4 z0) at the start) of another velocity;
    C = 0.95 (outside) does not synchronize."""
    w2 = g / z0
    for C in (1.2, 1.45):
        sim = simulate(periodic_orbit(C, 0.6, 0.0, z0), (0.02, 0.02), steps=40)
        assert abs(sim.L[-1]) < 1e-6 * abs(sim.L[0])
        Xd, Yd = sim.Xdot[-1], -sim.Ydot[-1]  # start of the next step
        assert Xd * Yd == pytest.approx(-w2 / 4, abs=1e-6)
        assert abs(Xd - periodic_orbit(C, 0.6).Xdot0) > 1e-3  # the gait velocity moved
    sim = simulate(periodic_orbit(0.95, 0.6, 0.0, z0), (0.02, 0.02), steps=10)
    assert abs(sim.L[-1]) > 2 * abs(sim.L[0])
    # "C = 1.45 is close to (43) [-Xdot0/Ydot0 = 1.529]: the synchronization is faster than
    # for C = 1.2": |L| shrinks per step by about |lambda_L| (0.13 vs 0.58)
    rates = {}
    for C in (1.2, 1.45):
        L = simulate(periodic_orbit(C, 0.6, 0.0, z0), (0.02, 0.02), steps=6).L
        rates[C] = np.abs(L[1:] / L[:-1])
        assert rates[C][-1] == pytest.approx(abs(lambda_L(C, 0.6, z0)), abs=0.02)
    assert rates[1.45].max() < 0.5 * rates[1.2].min()


def test_world_com_path_is_continuous_across_support_changes():
    """The world frame of eqs. (26), (32): the pre-impact CoM of step k (in its stance frame)
    and the post-impact CoM of step k + 1 (in the next one, lateral axis flipped) are the same
    world point with the same world velocity."""
    S, D = 0.4, 0.2
    o = periodic_orbit(1.3, 0.7, 0.02, z0)
    sim = simulate(o, (0.03, -0.02), steps=5, S=S, D=D)
    assert sim.fell is None and sim.steps == 5
    for k in range(sim.steps - 1):
        end = sim.paths[k].at(sim.duration[k])
        start = sim.paths[k + 1].at(0.0)
        pe = sim.to_world(k, end.X, end.Y, end.z)[0]
        ps = sim.to_world(k + 1, start.X, start.Y, start.z)[0]
        assert np.abs(pe - ps).max() < 1e-12
        ve = [S * end.Xdot[0], sim.lateral[k] * D * end.Ydot[0], end.zdot[0]]
        vs = [S * start.Xdot[0], sim.lateral[k + 1] * D * start.Ydot[0], start.zdot[0]]
        assert np.abs(np.subtract(ve, vs)).max() < 1e-9
        # the stance foot of step k + 1 is where the swing foot landed (eq. 32)
        assert start.X[0] == pytest.approx(o.X0, abs=1e-12)
    t, p = sim.com(samples_per_step=20)
    assert t.shape == (1 + 5 * 19,) and p.shape == (96, 3)  # one sample per support change
    assert np.all(np.diff(t) > 0)
    # the sagittal velocity of the (V)LIP stays positive on a forward gait: x increases
    # strictly, also across support changes, and by about one step length per step
    assert np.all(np.diff(p[:, 0]) > 0)
    assert p[-1, 0] - p[0, 0] == pytest.approx(5 * S, rel=0.1)
    # no jump at the support changes: the world increments there are like their neighbours
    dp = np.linalg.norm(np.diff(p, axis=0), axis=1)
    at = np.arange(19, 95, 19)
    assert np.all(dp[at] < 1.5 * dp[at - 1]) and np.all(dp[at - 1] < 1.5 * dp[at])
    with pytest.raises(ParameterError):
        sim.com(samples_per_step=1)


def test_falls_are_reported_not_returned_as_nan():
    sim = simulate(periodic_orbit(1.1, 0.7, 0.02, z0), (-1.5, 0.0), steps=5)
    assert sim.fell is not None and "falls back" in sim.fell
    assert sim.steps == 0 and not np.isnan(sim.X).any()


def test_bad_perturbation_raises():
    o = periodic_orbit(1.1, 0.7)
    with pytest.raises(ParameterError):
        simulate(o, (0.1,), steps=3)
    with pytest.raises(ParameterError):
        simulate(o, (0.1, float("nan")), steps=3)
    with pytest.raises(ParameterError):
        simulate(o, (0.1, 0.0), steps=0)
