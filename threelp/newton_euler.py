"""The 3LP equations of motion, assembled from the Newton–Euler equations of seed 000.

For every mass ``i`` (1 torso, 2 swing/trailing leg, 3 stance/leading leg), eqs. (2)–(3),

    m_i (ddot y_i + g) = f_i + F_i
    (X_i - y_i) x F_i + (x_i - y_i) x f_i + T_i + tau_i = I_i alpha_i

and for the massless pelvis, eq. (4),

    f_1 + f_2 + f_3 = 0,   tau_1 + tau_2 + tau_3 + (x_2 - x_1) x f_2 + (x_3 - x_1) x f_3 = 0,

with the geometry of eq. (1) and the phase rules: single support (5)–(6)
(``F_2 = T_2 = 0``, ``ddot X_3 = 0``, torques ``U + (t/t_ss) V``) and double support
(12)–(18) (both feet fixed, vertical load moving linearly from foot 2 to foot 3, the
ground moments and hip torques ramping as DESIGN.md item 7 reads them).

Everything is written in the slope frame (x up the slope, z normal to it): gravity is
``g (sin phi, 0, cos phi)`` in ``m (ddot y + g)``, the pelvis moves at the height
``H = h1 cos(phi)`` (a leg standing vertical in the world is straight, seed 001 sec. 4.1),
the torso CoM sits ``h3`` from the pelvis along ``(sin(theta + phi), 0, cos(theta + phi))``
and torso forces (push ``W`` and drag) act at ``push_height`` along the same axis. The
leg's angular acceleration is linearised as (foot - hip acceleration) / H.

Vertical forces are known constants (masses stay in planes), only the x and y moment
components enter (the transversal wrench absorbs z), so every equation is linear in the
unknown horizontal accelerations, internal forces and torques.  The equations are kept
as coefficient rows over ``[unknowns | X (6), R (13), 1]`` and solved numerically per
parameter set: one source of truth, nothing transcribed from the appendix.

Torque sign convention (DESIGN.md): sagittal entries are moments about -y, lateral
entries moments about +x; ``R = [U(4) V(4) W(4) d]`` with ``U, V = [hip_sag hip_lat
ankle_sag ankle_lat]`` and ``W = [F1x F1y T1_sag T1_lat]``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = [
    "DS_UNKNOWNS",
    "FORM_NAMES",
    "K_ONE",
    "K_R",
    "K_X",
    "NK",
    "SS_UNKNOWNS",
    "Parameters",
    "phase_forms",
    "phase_forms_array",
    "solve_phase",
]

# Known variables k = [X (6), R (13), 1].
K_X = slice(0, 6)
K_R = slice(6, 19)
K_ONE = 19
NK = 20
_U, _V, _W, _D = 6, 10, 14, 18

SS_UNKNOWNS = ("a2x", "a2y", "a1x", "a1y", "f1x", "f1y", "f2x", "f2y", "f3x", "f3y",
               "F3x", "F3y", "tau1x", "tau1y", "tau3x", "tau3y")
DS_UNKNOWNS = ("a1x", "a1y", "f1x", "f1y", "f2x", "f2y", "f3x", "f3y", "F2x", "F2y",
               "F3x", "F3y", "tau1x", "tau1y", "gamma_sag", "gamma_lat")


@dataclass(frozen=True)
class Parameters:
    """Numbers the equations need (SI units, angles [rad])."""

    m1: float
    m2: float
    h1: float
    h2: float
    h3: float
    h4: float  # push point along the torso axis, from the pelvis [m]
    w: float  # pelvis width [m]
    inertia: float  # leg inertia about its CoM [kg m^2]
    g: float
    slope: float
    torso_angle: float
    drag: float  # [N] along +x on the torso


class _Forms:
    """Linear forms over ``[unknowns | knowns]`` as coefficient rows."""

    def __init__(self, unknowns: tuple[str, ...]) -> None:
        self.index = {name: i for i, name in enumerate(unknowns)}
        self.nz = len(unknowns)
        self.n = self.nz + NK

    def u(self, name: str) -> np.ndarray:
        e = np.zeros(self.n)
        e[self.index[name]] = 1.0
        return e

    def k(self, j: int) -> np.ndarray:
        e = np.zeros(self.n)
        e[self.nz + j] = 1.0
        return e

    def const(self, c: float) -> np.ndarray:
        e = np.zeros(self.n)
        e[self.nz + K_ONE] = c
        return e

    def zero(self) -> np.ndarray:
        return np.zeros(self.n)


def _cross_xy(a: tuple, b: tuple) -> tuple[np.ndarray, np.ndarray]:
    """x and y components of ``a x b``; vertical components are numbers, horizontal forms."""
    ax, ay, az = a
    bx, by, bz = b
    return ay * bz - az * by, az * bx - ax * bz


def _phys(sag: np.ndarray, lat: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Convention (sag about -y, lat about +x) -> physical (x, y) moment components."""
    return lat, -sag


def solve_phase(p: Parameters, phase: str, r: float | np.ndarray
                ) -> tuple[tuple[str, ...], np.ndarray, dict[str, np.ndarray]]:
    """Solve the Newton–Euler system of ``phase`` ("ss" or "ds") at relative times ``r``.

    ``r`` is the phase time over the phase duration (``t / t_ss`` or ``t / t_ds``), a
    number or an array of them: time enters the equations only through it.  Returns
    ``(names, Z, vertical)``: the unknowns are ``z = Z[j] @ k`` at ``r[j]`` with
    ``k = [X (6), R (13), 1]``, and ``vertical`` holds the known vertical forces [N].
    """
    unknowns, L, eqs, _, vertical, nr = _assemble(p, phase, r)
    return unknowns, _solve(L, eqs, nr), vertical


# Names of the vectors ``phase_forms`` returns: geometry of eq. (1) (positions [m]),
# accelerations [m/s^2], forces [N] and moments [N m] of eqs. (2)-(4).
FORM_NAMES = ("x1", "x2", "x3", "X1", "X2", "X3", "y1", "y2", "y3", "a1", "a2",
              "F1", "F2", "F3", "f1", "f2", "f3", "T1", "T2", "T3", "tau1", "tau2", "tau3")


def phase_forms(p: Parameters, phase: str, r: float | np.ndarray
                ) -> tuple[dict[str, np.ndarray], dict[str, np.ndarray]]:
    """Every vector of the Newton–Euler system of ``phase`` at relative times ``r``.

    The same assembly and solution as ``solve_phase`` (one source of truth), with the
    unknowns substituted: ``horizontal[name]`` has shape ``(nr, 2, NK)`` and the physical
    slope-frame ``(x, y)`` components of the vector at ``r[j]`` are
    ``horizontal[name][j] @ k``; ``vertical[name]`` (``nr``) is its ``z`` component where the
    model knows it (positions and forces; moments have none: the transversal components
    are not part of the linear model, see ``threelp.wrenches``).  Moments are physical
    components (``x`` = lateral convention entry, ``y`` = minus the sagittal one).
    ``tau_i`` is the moment of the pelvis on body ``i``, ``T_i`` the ground's (``T1``: the
    external moment on the torso), ``f_i`` the force of the pelvis on body ``i``, ``F_i``
    the external force (ground on the feet, push and drag on the torso).
    """
    C, zs = phase_forms_array(p, phase, r)
    return {name: C[:, j] for j, name in enumerate(FORM_NAMES)}, zs


def phase_forms_array(p: Parameters, phase: str, r: float | np.ndarray
                      ) -> tuple[np.ndarray, dict[str, np.ndarray]]:
    """``phase_forms`` stacked: ``C`` of shape ``(nr, len(FORM_NAMES), 2, NK)``."""
    _, L, eqs, named, _, nr = _assemble(p, phase, r)
    Z = _solve(L, eqs, nr)
    nf = len(FORM_NAMES)
    F = np.empty((nr, nf, 2, L.n))
    zs: dict[str, np.ndarray] = {}
    one = np.ones(nr)
    for j, name in enumerate(FORM_NAMES):
        vec = named[name]
        F[:, j, 0] = vec[0]
        F[:, j, 1] = vec[1]
        if len(vec) == 3:
            zs[name] = np.asarray(vec[2], dtype=float).reshape(-1) * one
    Fu = F[..., : L.nz].reshape(nr, 2 * nf, L.nz)
    C = F[..., L.nz:] + (Fu @ Z).reshape(nr, nf, 2, NK)
    return C, zs


def _solve(L: _Forms, eqs: list[np.ndarray], nr: int) -> np.ndarray:
    """``Z`` with ``z = Z[j] @ k``: the linear system ``G z + E_k k = 0`` solved per time."""
    E = np.empty((nr, len(eqs), L.n))
    for i, e in enumerate(eqs):
        E[:, i] = e
    G, Hk = E[:, :, : L.nz], -E[:, :, L.nz:]
    return np.linalg.solve(G, Hk)


def _assemble(p: Parameters, phase: str, r: float | np.ndarray
              ) -> tuple[tuple[str, ...], _Forms, list[np.ndarray], dict[str, tuple],
                         dict[str, np.ndarray], int]:
    """The Newton–Euler equations of ``phase`` as forms, and the named vectors in them."""
    r = np.atleast_1d(np.asarray(r, dtype=float))[:, None]  # (nr, 1) broadcasts over forms
    unknowns = SS_UNKNOWNS if phase == "ss" else DS_UNKNOWNS
    L = _Forms(unknowns)
    u, k, const = L.u, L.k, L.const
    H = p.h1 * math.cos(p.slope)
    gn, gt = p.g * math.cos(p.slope), p.g * math.sin(p.slope)
    rho = p.h2 / p.h1
    ex, ez = math.sin(p.torso_angle + p.slope), math.cos(p.torso_angle + p.slope)
    N = (p.m1 + 2.0 * p.m2) * gn
    d = k(_D)

    # Geometry, eq. (1): horizontal parts are forms, vertical parts numbers.
    x1 = (k(2), k(3), H)
    x2 = (k(2), k(3) + 0.5 * p.w * d, H)
    x3 = (k(2), k(3) - 0.5 * p.w * d, H)
    X2 = (k(0), k(1), 0.0)
    X3 = (k(4), k(5), 0.0)

    def sub(a: tuple, b: tuple) -> tuple:
        return (a[0] - b[0], a[1] - b[1], a[2] - b[2])

    def leg_com(hip: tuple, foot: tuple) -> tuple:
        return tuple((1.0 - rho) * h + rho * f for h, f in zip(hip, foot, strict=True))

    y2, y3 = leg_com(x2, X2), leg_com(x3, X3)
    x1_minus_y1 = (const(-p.h3 * ex), L.zero(), -p.h3 * ez)
    X1_minus_y1 = (const((p.h4 - p.h3) * ex), L.zero(), (p.h4 - p.h3) * ez)

    # Accelerations: the torso moves with the pelvis; legs interpolate hip and foot.
    a1 = (u("a1x"), u("a1y"))
    a2 = (u("a2x"), u("a2y")) if phase == "ss" else (L.zero(), L.zero())
    zero2 = (L.zero(), L.zero())

    # Vertical forces (known): eqs. (2) z-rows, (5) and (13)-(14).
    if phase == "ss":
        F2z, F3z = 0.0 * r, N + 0.0 * r
    else:
        F2z, F3z = (1.0 - r) * N, r * N
    f1z, f2z, f3z = p.m1 * gn, p.m2 * gn - F2z, p.m2 * gn - F3z

    F1 = (k(_W) + const(p.drag), k(_W + 1), 0.0)
    f1 = (u("f1x"), u("f1y"), f1z)
    f2 = (u("f2x"), u("f2y"), f2z)
    f3 = (u("f3x"), u("f3y"), f3z)
    F2 = (u("F2x"), u("F2y"), F2z) if phase == "ds" else (L.zero(), L.zero(), 0.0)
    F3 = (u("F3x"), u("F3y"), F3z)

    T1 = _phys(k(_W + 2), k(_W + 3))
    tau1 = (u("tau1x"), u("tau1y"))
    if phase == "ss":
        # eq. (6): U + (t / t_ss) V for the swing hip and the stance ankle.
        tau2 = _phys(k(_U) + r * k(_V), k(_U + 1) + r * k(_V + 1))
        T3 = _phys(k(_U + 2) + r * k(_V + 2), k(_U + 3) + r * k(_V + 3))
        T2 = zero2
        tau3 = (u("tau3x"), u("tau3y"))
    else:
        # eqs. (15)-(18), DESIGN.md item 7: carried-over terms mirrored and ramping out,
        # continuing terms ramping in, the stance-hip function in both hips alike.
        gs, gl = u("gamma_sag"), u("gamma_lat")
        tau2 = _phys(r * k(_U) + (1 - r) * gs, r * k(_U + 1) + (1 - r) * gl)
        tau3 = _phys((1 - r) * (k(_U) + k(_V)) + r * gs,
                     -(1 - r) * (k(_U + 1) + k(_V + 1)) + r * gl)
        T2 = _phys((1 - r) * (k(_U + 2) + k(_V + 2)), -(1 - r) * (k(_U + 3) + k(_V + 3)))
        T3 = _phys(r * k(_U + 2), r * k(_U + 3))

    eqs: list[np.ndarray] = []
    # Torso, eqs. (2)-(3): no rotation.
    eqs += [p.m1 * a1[0] + const(p.m1 * gt) - f1[0] - F1[0], p.m1 * a1[1] - f1[1] - F1[1]]
    m_a, m_b = _cross_xy(X1_minus_y1, F1), _cross_xy(x1_minus_y1, f1)
    eqs += [m_a[i] + m_b[i] + T1[i] + tau1[i] for i in range(2)]
    # Legs, eqs. (2)-(3) with the linearised leg rotation.
    for hip, foot, y, ai, f, F, T, tau in ((x2, X2, y2, a2, f2, F2, T2, tau2),
                                            (x3, X3, y3, zero2, f3, F3, T3, tau3)):
        acc = [(1.0 - rho) * a1[i] + rho * ai[i] for i in range(2)]
        eqs += [p.m2 * acc[0] + const(p.m2 * gt) - f[0] - F[0], p.m2 * acc[1] - f[1] - F[1]]
        m_a, m_b = _cross_xy(sub(foot, y), F), _cross_xy(sub(hip, y), f)
        rel = [ai[i] - a1[i] for i in range(2)]  # foot minus hip acceleration
        alpha = (rel[1] / H, -rel[0] / H)
        eqs += [m_a[i] + m_b[i] + T[i] + tau[i] - p.inertia * alpha[i] for i in range(2)]
    # Massless pelvis, eq. (4).
    eqs += [f1[i] + f2[i] + f3[i] for i in range(2)]
    m_2, m_3 = _cross_xy(sub(x2, x1), f2), _cross_xy(sub(x3, x1), f3)
    eqs += [tau1[i] + tau2[i] + tau3[i] + m_2[i] + m_3[i] for i in range(2)]

    nr = r.shape[0]
    one = np.ones(nr)
    vertical = {"F2z": F2z[:, 0] * one, "F3z": F3z[:, 0] * one, "f1z": f1z * one,
                "f2z": f2z[:, 0] * one, "f3z": f3z[:, 0] * one}
    y1 = (k(2) + const(p.h3 * ex), k(3), H + p.h3 * ez)
    X1 = (k(2) + const(p.h4 * ex), k(3), H + p.h4 * ez)
    acc2 = a2 if phase == "ss" else zero2
    named = {"x1": x1, "x2": x2, "x3": x3, "X1": X1, "X2": X2, "X3": X3, "y1": y1,
             "y2": y2, "y3": y3, "a1": a1, "a2": acc2, "F1": F1, "F2": F2, "F3": F3,
             "f1": f1, "f2": f2, "f3": f3, "T1": T1, "T2": T2, "T3": T3, "tau1": tau1,
             "tau2": tau2, "tau3": tau3}
    return unknowns, L, eqs, named, vertical, nr
