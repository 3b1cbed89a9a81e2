"""The Newton–Euler derived phase equations against the appendix of seed 000 and physics."""

from __future__ import annotations

import math

import numpy as np
import pytest

from tests.conftest import random_model
from threelp import Body, Model
from threelp.newton_euler import K_ONE, NK

I2 = np.eye(2)


def _appendix(body: Body, g: float, t: float, t_ds: float) -> tuple[np.ndarray, np.ndarray]:
    """C_X^ss and C_X^ds of seed 000 eqs. (45)-(47), the DS X3 column fixed (DESIGN item 3)."""
    m1, m2, h1, h2, h3 = body.m1, body.m2, body.h1, body.h2, body.h3
    u, v = h3 + h1, h2 - h1
    c1 = m1 * u * h1 + m2 * v**2
    c2 = m1 * u * h1 + 2 * m2 * v**2
    c3 = -m1 * h1 + m2 * v - m2 * h1
    c4 = (-1 + 2 * t / t_ds) * h1 + v
    ss = g / c1 * np.block([
        [(-c2 / h2 + m2 * v) * I2, m1 * h1 * (v + u) / h2 * I2, v * c3 / h2 * I2],
        [m2 * h1 * I2, (m1 * h1 - m2 * v) * I2, c3 * I2],
        [np.zeros((2, 6))]])
    c5 = (1 - 2 * t / t_ds) * h1 + v
    ds = g * h1 * m1 / c2 * np.block([
        [np.zeros((2, 6))],
        [(-1 + t / t_ds) * I2, I2, -t / t_ds * I2],
        [np.zeros((2, 6))]]) + g * m2 / c2 * np.block([
            [np.zeros((2, 6))], [c4 * I2, -2 * v * I2, c5 * I2], [np.zeros((2, 6))]])
    return ss, ds


@pytest.mark.parametrize("body", [Body.ijrr_adult(), Body.ijrr_kid()])
@pytest.mark.parametrize("t_frac", [0.0, 0.3, 1.0])
def test_C_X_equals_appendix(body: Body, t_frac: float) -> None:
    model = Model(body)
    t_ds, t_ss = 0.1, 0.5
    ss_ref, ds_ref = _appendix(body, model.gravity, t_frac * t_ds, t_ds)
    ss = model.equations("ss", t_ds, t_ss).matrices(t_frac * t_ss)["C_X"]
    ds = model.equations("ds", t_ds, t_ss).matrices(t_frac * t_ds)["C_X"]
    np.testing.assert_allclose(ss, ss_ref, rtol=0, atol=1e-12)
    np.testing.assert_allclose(ds, ds_ref, rtol=0, atol=1e-12)


def test_design_oracle_entries(adult: Model) -> None:
    ss = adult.equations("ss", 0.1, 0.5).matrices(0.0)
    ds = adult.equations("ds", 0.1, 0.5).matrices(0.05)
    np.testing.assert_allclose(ss["C_X"][0, [0, 2, 4]], [-34.10505, 15.47542, 18.62963],
                               atol=5e-6)
    np.testing.assert_allclose(ss["C_X"][2, [0, 2, 4]], [1.93617, 8.52257, -10.45874], atol=5e-6)
    assert ss["C_U"][0, 0] == pytest.approx(0.76688, abs=5e-6)  # not 9.3176: a 1/m2 factor
    assert ss["C_U"][2, 2] == pytest.approx(-0.01624, abs=5e-6)  # ankle, single support
    assert ds["C_U"][2, 2] == pytest.approx(-0.01515, abs=5e-6)  # same sign in double support
    # C_d^ss uses half the hip separation: g (w/2)/c1 [c2/h2; m2 v]
    b = adult.body
    u, v = b.h3 + b.h1, b.h2 - b.h1
    c1 = b.m1 * u * b.h1 + b.m2 * v**2
    c2 = c1 + b.m2 * v**2
    half = b.pelvis_width / 2
    assert ss["C_d"][1] == pytest.approx(9.81 * half / c1 * c2 / b.h2, rel=1e-12)
    assert ss["C_d"][3] == pytest.approx(9.81 * half / c1 * b.m2 * v, rel=1e-12)
    assert np.all(ds["C_d"] == pytest.approx(0.0, abs=1e-12))
    # C_W with the force at the torso CoM: pelvis row h1/c1 [u, -1] (single support)
    np.testing.assert_allclose(ss["C_W"][2, [0, 2]], [b.h1 / c1 * u, -b.h1 / c1], rtol=1e-12)


def test_hip_entry_has_units_of_inverse_mass() -> None:
    """C_U^ss swing/hip = h1 c2 / (c1 h2^2 m2) [1/(kg m)]: scaling masses scales it by 1/s."""
    rng = np.random.default_rng(3)
    for _ in range(5):
        b = Body(m1=rng.uniform(10, 80), m2=rng.uniform(2, 20), h1=rng.uniform(0.4, 1.2),
                 h2=0.0 + 0.35 * 1.0, h3=rng.uniform(0.2, 0.5), pelvis_width=0.2)
        u, v = b.h3 + b.h1, b.h2 - b.h1
        c1 = b.m1 * u * b.h1 + b.m2 * v**2
        c2 = c1 + b.m2 * v**2
        C = Model(b).equations("ss", 0.1, 0.5).matrices(0.0)
        assert C["C_U"][0, 0] == pytest.approx(b.h1 * c2 / (c1 * b.h2**2 * b.m2), rel=1e-12)
        heavy = Model(b.with_(m1=3 * b.m1, m2=3 * b.m2)).equations("ss", 0.1, 0.5).matrices(0.0)
        np.testing.assert_allclose(heavy["C_U"], C["C_U"] / 3, rtol=1e-10, atol=1e-14)
        np.testing.assert_allclose(heavy["C_X"], C["C_X"], rtol=1e-10, atol=1e-12)


def test_every_C_X_row_sums_to_zero() -> None:
    """Translation invariance: moving everything by a constant changes no acceleration."""
    rng = np.random.default_rng(4)
    for _ in range(20):
        model = random_model(rng)
        for phase in ("ss", "ds"):
            eq = model.equations(phase, 0.12, 0.45)
            for t in (0.0, 0.05, 0.12):
                CX = eq.matrices(t)["C_X"]
                np.testing.assert_allclose(CX.sum(axis=1), 0.0, atol=1e-9 * np.abs(CX).max())


def _mirror_k(k: np.ndarray) -> np.ndarray:
    """y -> -y, d -> -d: lateral positions, lateral inputs and W's lateral entries."""
    m = k.copy()
    m[[1, 3, 5]] *= -1  # X2y, x1y, X3y
    m[6 + np.array([1, 3, 5, 7])] *= -1  # U, V lateral (hip, ankle)
    m[6 + 9] *= -1  # F1y
    m[6 + 11] *= -1  # T1 lateral
    m[6 + 12] *= -1  # d
    return m


def test_mirror_symmetry() -> None:
    rng = np.random.default_rng(5)
    for _ in range(10):
        model = random_model(rng)
        for phase in ("ss", "ds"):
            eq = model.equations(phase, 0.1, 0.5)
            for t in (0.0, 0.04, 0.1):
                k = rng.standard_normal(NK)
                k[K_ONE] = 1.0
                a, am = eq.at(t) @ k, eq.at(t) @ _mirror_k(k)
                np.testing.assert_allclose(am[[0, 2, 4]], a[[0, 2, 4]], atol=1e-10)
                np.testing.assert_allclose(am[[1, 3, 5]], -a[[1, 3, 5]], atol=1e-10)


def test_double_support_is_affine_in_time() -> None:
    """The affine form (fitted at r = 1/4, 3/4) against the Newton–Euler solve at three more."""
    rng = np.random.default_rng(6)
    for _ in range(5):
        model = random_model(rng)
        t_ds = 0.2
        eq = model.equations("ds", t_ds, 0.5)
        r = np.array([0.0, 0.5, 0.9])
        names, Z, _ = model.solve("ds", r)
        i = names.index("a1x")
        for j, rj in enumerate(r):
            np.testing.assert_allclose(eq.at(rj * t_ds)[2:4], Z[j, i:i + 2], atol=1e-10)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return np.cross(a, b)


@pytest.mark.parametrize("phase", ["ss", "ds"])
def test_angular_momentum_balance_about_the_stance_foot(phase: str) -> None:
    """An independent check of the solved system: the whole body's x/y angular momentum
    balance about X3 (external moments = rate of angular momentum), computed here with
    full 3D vectors from the solved forces and accelerations."""
    rng = np.random.default_rng(7)
    for _ in range(8):
        model = random_model(rng)
        p = model.parameters
        r = float(rng.uniform(0.05, 0.95))
        X = rng.normal(0, 0.2, 6)
        R = rng.normal(0, 20, 13)
        R[12] = rng.choice([-1.0, 1.0])
        k = np.concatenate([X, R, [1.0]])
        names, Z, vert = model.solve(phase, r)
        z = dict(zip(names, Z[0] @ k, strict=True))
        H = p.h1 * math.cos(p.slope)
        g = p.g * np.array([math.sin(p.slope), 0.0, math.cos(p.slope)])
        e = np.array([math.sin(p.torso_angle + p.slope), 0, math.cos(p.torso_angle + p.slope)])
        d, w, rho = R[12], p.w, p.h2 / p.h1
        x1 = np.array([X[2], X[3], H])
        off = np.array([0.0, w * d / 2, 0.0])
        x2, x3 = x1 + off, x1 - off
        X2, X3 = np.array([X[0], X[1], 0.0]), np.array([X[4], X[5], 0.0])
        y1, y2, y3 = x1 + p.h3 * e, x2 + rho * (X2 - x2), x3 + rho * (X3 - x3)
        a1 = np.array([z["a1x"], z["a1y"], 0.0])
        a2 = np.array([z["a2x"], z["a2y"], 0.0]) if phase == "ss" else np.zeros(3)
        acc = {1: a1, 2: (1 - rho) * a1 + rho * a2, 3: (1 - rho) * a1}
        mass = {1: p.m1, 2: p.m2, 3: p.m2}
        pos = {1: y1, 2: y2, 3: y3}
        F1 = np.array([R[8] + p.drag, R[9], 0.0])
        X1 = x1 + p.h4 * e
        F3 = np.array([z["F3x"], z["F3y"], vert["F3z"][0]])
        s = 1.0 if phase == "ds" else 0.0
        F2 = np.array([z.get("F2x", 0.0), z.get("F2y", 0.0), vert["F2z"][0]])

        def moment(sag: float, lat: float) -> np.ndarray:
            return np.array([lat, -sag, 0.0])

        if phase == "ss":
            T3 = moment(R[2] + r * R[6], R[3] + r * R[7])
            T2 = np.zeros(3)
        else:
            T3 = moment(r * R[2], r * R[3])
            T2 = moment((1 - r) * (R[2] + R[6]), -(1 - r) * (R[3] + R[7]))
        T1 = moment(R[10], R[11])
        ext = (_cross(X1 - X3, F1) + _cross(X3 - X3, F3) + s * _cross(X2 - X3, F2) + T1 + T2
               + T3)
        ext += sum(_cross(pos[i] - X3, -mass[i] * g) for i in (1, 2, 3))
        rate = sum(_cross(pos[i] - X3, mass[i] * acc[i]) for i in (1, 2, 3))
        rel2, rel3 = a2 - a1, -a1  # foot minus hip accelerations
        rate = rate + p.inertia * (np.array([rel2[1], -rel2[0], 0]) +
                                   np.array([rel3[1], -rel3[0], 0])) / H
        np.testing.assert_allclose(ext[:2], rate[:2], atol=1e-8 * model.weight)
