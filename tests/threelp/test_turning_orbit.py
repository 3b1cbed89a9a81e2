"""The turning orbit in closed form (issue 17, ``threelp.turning``): the yawed stride maps
against the explicit landing rotation, the orbit against a general-purpose constrained
optimizer on the same problem and against the walker's own steady turn."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import minimize

from threelp.turning import TurnMaps
from threelp.walker import GaitParameters, Walker
from threelp.yaw import landing_map

GAITS = [GaitParameters(), GaitParameters(speed=2.0, step_frequency=2.4),
         GaitParameters(slope=0.15), GaitParameters(speed=0.0)]


def _turns(params: GaitParameters) -> TurnMaps:
    return Walker.from_parameters(params).controller.turns


@pytest.mark.parametrize("params", GAITS)
def test_the_yawed_stride_map_is_the_landing_rotation_applied(params: GaitParameters) -> None:
    """Oracle: ``L landing_map(a)`` (the 12 x 12 rotation built from cosines) times the
    stride map, against ``maps`` (a combination of three precomputed terms)."""
    tm = _turns(params)
    for a in (-0.52, -0.1, 1e-6, 0.3, 0.52, 1.5):
        A, B, c = tm.maps(a)
        La = tm.L @ landing_map(a)
        np.testing.assert_allclose(A, La @ tm.AM, atol=1e-12)
        np.testing.assert_allclose(B, La @ tm.B8, atol=1e-9)  # entries ~1e3 per N m
        np.testing.assert_allclose(c, La @ tm.end - tm.L @ tm.end, atol=1e-12)


def _slsqp_cycle(tm: TurnMaps, a: float) -> tuple[np.ndarray, np.ndarray]:
    """The turning orbit's problem stated from its definition (least stage cost, the two
    yawed strides closing the cycle, the swing foot beside the stance foot where they
    overlap) and solved by SLSQP: ``(E_a, dU_a)``."""
    F = []
    for x in (a, -a):
        A, B, c = tm.maps(x)
        F.append((A + B @ tm.N_E, B @ tm.N_u, c))
    n = len(tm.side0)
    scale = np.r_[np.ones(6), np.full(6, 100.0)] * np.ones((2, 1))  # [m], [N m]
    scale = scale.ravel()

    def parts(y: np.ndarray) -> list[np.ndarray]:
        z = y * scale
        return [z[0:6], z[6:12], z[12:18], z[18:24]]

    def cost(y: np.ndarray) -> float:
        E1, u1, E2, u2 = parts(y)
        return float(E1 @ tm.Q @ E1 + u1 @ tm.R @ u1 + E2 @ tm.Q @ E2 + u2 @ tm.R @ u2)

    def cycle(y: np.ndarray) -> np.ndarray:
        E1, u1, E2, u2 = parts(y)
        return np.r_[F[0][0] @ E1 + F[0][1] @ u1 + F[0][2] - E2,
                     F[1][0] @ E2 + F[1][1] @ u2 + F[1][2] - E1]

    def beside(y: np.ndarray) -> np.ndarray:
        E1, u1, E2, u2 = parts(y)
        out = []
        for k, (E, u) in enumerate(((E1, u1), (E2, u2))):
            side = tm.side0 + tm.side_E @ E + tm.side_U @ (tm.N_E @ E + tm.N_u @ u)
            out.append((tm.side_max - side)[tm.overlap[k * n:(k + 1) * n]])
        return np.concatenate(out)

    res = minimize(cost, np.zeros(24), method="SLSQP",
                   constraints=[{"type": "eq", "fun": cycle}, {"type": "ineq", "fun": beside}],
                   options={"ftol": 1e-16, "maxiter": 500})
    assert res.success, res.message
    E1, u1, _, _ = parts(res.x)
    return E1, tm.N_E @ E1 + tm.N_u @ u1


@pytest.mark.parametrize("params", GAITS[:2])
@pytest.mark.parametrize("a", [0.05, -0.35, 0.5])
def test_the_turning_orbit_is_the_constrained_optimum(params: GaitParameters,
                                                      a: float) -> None:
    """Oracle: SLSQP on the problem as defined (measured agreement 7e-9 m, 3e-6 N m)."""
    tm = _turns(params)
    E, dU, *_ = tm.reference(a)
    E_opt, dU_opt = _slsqp_cycle(tm, a)
    np.testing.assert_allclose(E, E_opt, atol=1e-7)
    np.testing.assert_allclose(dU, dU_opt, atol=1e-4)


@pytest.mark.parametrize("rate", [0.5, -0.8])
def test_a_steady_turn_starts_its_strides_on_the_turning_orbit(rate: float) -> None:
    """Oracle: the walker, simulated in closed form through many landings of a constant
    turn, starts each stride at the orbit's stride-start error for its landing's yaw."""
    w = Walker.from_parameters(GaitParameters())
    w.set(turn_rate=rate)
    for _ in range(30):
        s = w.snapshot()
        w.advance(s.t_ds + s.t_ss - s.stride_time)
    tm = w.controller.turns
    for _ in range(2):
        a = -w.d * w.turn  # the landing's yaw in the right-stance frame
        np.testing.assert_allclose(w.errors[-1], tm.reference(a)[0], atol=1e-9)
        assert np.abs(w.errors[-1] - tm.reference(-a)[0]).max() > 1e-3  # sides differ
        s = w.snapshot()
        w.advance(s.t_ds + s.t_ss - s.stride_time)
