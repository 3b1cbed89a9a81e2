"""Turning: the stride frame yaws at touch-down.

The 3LP equations stay in the stride frame (x along the stride's heading).  A turn by
``dpsi`` [rad] (left +) happens at a touch-down: the new stride frame is the old one yawed
by ``dpsi`` about the landing foot, so every point keeps its place in the world and only
its coordinates change,

    p' = X + R(-dpsi) (p - X),   v' = R(-dpsi) v,

``X`` the landing foot (the new stance foot), ``R`` the 2D rotation, for the positions
``X2, x1, X3`` and the velocities of the state ``Q`` (``turn_map``, a 12 x 12 matrix: the
rotation is linear in ``Q`` because ``X`` is part of ``Q``).  The world heading grows by
``dpsi``.  Nothing physical happens at the yaw: the walker turns because the controller,
which knows the yaw planned for the stride's landing, steers the pelvis and places the
swing foot so the next stride starts near its orbit in the yawed frame
(``threelp.stepping``: the next stride-start error is taken in the new frame).
"""

from __future__ import annotations

import math
from collections import OrderedDict
from typing import TYPE_CHECKING

import numpy as np
from scipy.linalg.lapack import dgetrf, dgetrs

from threelp.control import _FREE, LIMIT_TOLERANCE, M_HAT, NEAR
from threelp.least_squares import solve_or_lstsq
from threelp.step_limits import AHEAD, FEET_MARGIN, SIDE
from threelp.swing_knot import Plan
from threelp.yaw import landing_map

if TYPE_CHECKING:
    from threelp.control import TimeProjection

__all__ = ["REFERENCE_CACHE", "TurnMaps"]

REFERENCE_CACHE = 64  # turning orbits kept per controller (both signs of a yaw)
SIDE_SAMPLES = 20  # swing samples where a turning orbit's feet must clear each other
OVERLAP_SLACK = 0.02  # [m] the feet count as overlapping this much beyond a foot length


class TurnMaps:
    """The turning orbits of a ``TimeProjection`` and its stride map with a yawed landing.

    With the frame yawed by ``a`` [rad] at the landing (right-stance frame, coordinates
    rotated by ``a``), the next stride-start error is affine in this one's and in the
    correction ``dU`` (8):  ``E' = A_a E + B_a dU + c_a`` (``maps``).  A constant turn is
    a 2-cycle in the right-stance frame (the left-stance strides are mirrored, so their
    yaw is ``-a``); its orbit (``reference``) is the one of least DLQR stage cost.
    """

    def __init__(self, ctrl: TimeProjection) -> None:
        g = ctrl.gait
        A, B, _ = ctrl.flow.transition(g.t_stride)
        self.AM = A @ M_HAT  # (12, 6)
        self.B8 = B[:, :8]  # (12, 8)
        self.end = g.state(g.t_stride)
        self.L = ctrl.planner.L
        self.Lend = self.L @ self.end
        # dU = N_E E + N_u u: the free inputs u (6) placed, the swing-hip ramps stopping
        # the landing foot (its velocity rows 6, 7 of the stride-end state)
        G = self.B8[6:8][:, [4, 5]]
        Gi = np.linalg.inv(G)
        self.N_u = np.zeros((8, 6))
        self.N_u[list(_FREE), range(6)] = 1.0
        self.N_u[[4, 5]] = -Gi @ self.B8[6:8][:, list(_FREE)]
        self.N_E = np.zeros((8, 6))
        self.N_E[[4, 5]] = -Gi @ self.AM[6:8]
        h1, grav = g.model.body.h1, g.model.gravity
        self.Q = np.diag([1 / h1**2] * 4 + [1 / (h1 * grav)] * 2)
        self.R = np.diag(ctrl.input_weights[list(_FREE)])
        self._init_sides(ctrl)
        self._init_closed_form()
        self._cache: OrderedDict[float, tuple[np.ndarray, ...]] = OrderedDict()

    def _init_sides(self, ctrl: TimeProjection) -> None:
        """The swing foot's side of the stance foot along single support (SIDE_SAMPLES),
        affine in E and dU, where the feet overlap sagittally on the gait."""
        g, pl = ctrl.gait, ctrl.planner
        ybar = np.concatenate([g.Q0, g.R, [1.0]])
        side0, side_E, side_U, ahead = [], [], [], []
        for t in g.t_ds + g.t_ss * np.arange(1, SIDE_SAMPLES + 1) / SIDE_SAMPLES:
            Gt = ctrl.flow._map(float(t))
            side0.append(SIDE @ Gt @ ybar)
            side_E.append(SIDE @ Gt[:, :12] @ M_HAT)
            side_U.append(SIDE @ Gt[:, 12:20])
            ahead.append(AHEAD @ Gt @ ybar)
        self.side0, self.side_E, self.side_U = np.array(side0), np.array(side_E), \
            np.array(side_U)
        self.overlap = np.tile(np.abs(np.array(ahead)) < pl.clear + OVERLAP_SLACK, 2)
        # as far apart as on the straight gait (or a foot width and a margin if closer)
        near = self.side0[self.overlap[:len(self.side0)]]
        self.side_max = min(-(pl.w_min + 2 * FEET_MARGIN),
                            float(near.max()) if near.size else -np.inf)

    def _init_closed_form(self) -> None:
        """``maps`` and the cycle's KKT system in closed form in ``(cos a, sin a)``.

        ``landing_map(a) = P_0 + cos(a) P_c + sin(a) P_s`` (its entries are ``cos a``,
        ``sin a`` and ``1 - cos a`` times 0 or +-1), so every map of a yawed landing is
        ``K_0 + cos(a) K_c + sin(a) K_s`` with ``K_k = L P_k [AM  B8  end  AM + B8 N_E
        B8 N_u]`` (6 x 27, ``L end`` taken off the constant term of ``c_a``).  The KKT
        matrix of ``_cycle`` is assembled once with the cost and the side rows; a yaw
        only writes its stride maps into the constraint rows."""
        P = [landing_map(x) for x in (0.0, math.pi, 0.5 * math.pi)]
        P0 = np.rint(0.5 * (P[0] + P[1]))  # integer entries: exact
        terms = (P0, np.rint(0.5 * (P[0] - P[1])), np.rint(P[2] - P0))
        G = np.hstack([self.AM, self.B8, self.end[:, None], self.AM + self.B8 @ self.N_E,
                       self.B8 @ self.N_u])
        self._K = np.array([self.L @ Pk @ G for Pk in terms])  # (3, 6, 27)
        self._K[0, :, 14] -= self.Lend
        n = len(self.side0)
        S = np.zeros((2 * n, 24))  # the swing foot's side along both strides: s0 + S z
        for k in range(2):
            S[k * n:(k + 1) * n, 12 * k:12 * k + 6] = self.side_E + self.side_U @ self.N_E
            S[k * n:(k + 1) * n, 12 * k + 6:12 * k + 12] = self.side_U @ self.N_u
        self._S, self._s0 = S, np.tile(self.side0, 2)
        kkt = np.zeros((36 + 2 * n, 36 + 2 * n))  # [z (24), cycle (12), sides (2 n)]
        for k, W in enumerate((self.Q, self.R, self.Q, self.R)):
            kkt[6 * k:6 * k + 6, 6 * k:6 * k + 6] = 2.0 * W
        kkt[36:, :24], kkt[:24, 36:] = S, S.T
        I6 = np.eye(6)
        kkt[24:30, 12:18] = kkt[30:36, 0:6] = -I6  # E_b = F_a(E_a, u_a), E_a = F_b(..)
        kkt[12:18, 24:30] = kkt[0:6, 30:36] = -I6
        self._kkt = kkt
        self._rhs = np.concatenate([np.zeros(24), np.zeros(12), self.side_max - self._s0])

    def _terms(self, a: float) -> np.ndarray:
        """``K_0 + cos(a) K_c + sin(a) K_s`` (6, 27): ``[A_a  B_a  c_a  F_E  F_u]``."""
        K = self._K
        return K[0] + math.cos(a) * K[1] + math.sin(a) * K[2]

    def maps(self, a: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(A_a (6, 6), B_a (6, 8), c_a (6))``: ``L landing_map(a)`` applied to the
        stride map, in closed form (``_init_closed_form``)."""
        X = self._terms(a)
        return X[:, 0:6], X[:, 6:14], X[:, 14]

    def reference(self, a: float) -> tuple[np.ndarray, ...]:
        """``(E_a, dU_a, A_a, B_a, c_a)``: the stride-start error and correction of the
        turning orbit's stride that lands yawed by ``a`` and that stride's map (cached)."""
        hit = self._cache.get(a)
        if hit is None:
            (Ea, ua), (Eb, ub) = self._cycle(a)
            self._cache[a] = hit = (Ea, ua, *self.maps(a))
            self._cache[-a] = (Eb, ub, *self.maps(-a))
            while len(self._cache) > REFERENCE_CACHE:
                self._cache.popitem(last=False)
        return hit

    def _cycle(self, a: float) -> tuple[tuple[np.ndarray, np.ndarray], ...]:
        """The 2-cycle of yaws ``a, -a``: ``((E_a, dU_a), (E_b, dU_b))`` minimizing
        ``sum (E' Q E + u' R u)`` subject to ``E_b = F_a(E_a, u_a)``, ``E_a = F_b(E_b, u_b)``
        and the swing foot passing the stance foot a foot width (and a margin) beside it
        (active set: the most violated swing sample of each stride held on its bound
        until none is violated; each pass one KKT solve)."""
        Xa, Xb = self._terms(a), self._terms(-a)
        kkt, rhs = self._kkt.copy(), self._rhs.copy()
        for r, X in ((24, Xa), (30, Xb)):  # F = (A + B N_E) E + B N_u u + c
            col = 0 if r == 24 else 12
            kkt[r:r + 6, col:col + 6], kkt[r:r + 6, col + 6:col + 12] = X[:, 15:21], \
                X[:, 21:27]
            kkt[col:col + 6, r:r + 6], kkt[col + 6:col + 12, r:r + 6] = X[:, 15:21].T, \
                X[:, 21:27].T
            rhs[r:r + 6] = -X[:, 14]
        # the cycle's KKT system factored once; a held set h of side rows then costs the
        # responses Y_h to their multipliers and their Schur complement (bordered KKT):
        # z = z0 - Y_h l,  S_h Y_h l = S_h z0 - b_h
        lu, piv, info = dgetrf(kkt[:36, :36])  # LAPACK directly: a few us, not tens
        if info != 0:
            raise np.linalg.LinAlgError(f"turning-orbit KKT matrix singular at yaw {a}")
        z0 = dgetrs(lu, piv, rhs[:36])[0][:24]
        S, s0, n, b = self._S, self._s0, len(self.side0), rhs[36:]
        held: list[int] = []
        Yh = np.zeros((24, 0))
        z = z0
        for _ in range(2 * n):
            over = (s0 + S @ z - self.side_max) * self.overlap
            new = [k * n + int(np.argmax(over[k * n:(k + 1) * n])) for k in range(2)
                   if over[k * n:(k + 1) * n].max() > 1e-9]
            if not new:
                break
            held += new
            Y = dgetrs(lu, piv, kkt[:36, [36 + k for k in new]])[0][:24]
            Yh = np.hstack([Yh, Y])
            Sh = S[held]
            lam = solve_or_lstsq(Sh @ Yh, Sh @ z0 - b[held])  # a held row repeated: lstsq
            z = z0 - Yh @ lam
        E1, u1, E2, u2 = z[0:6], z[6:12], z[12:18], z[18:24]
        return ((E1, self.N_E @ E1 + self.N_u @ u1), (E2, self.N_E @ E2 + self.N_u @ u2))

    def plan(self, ctrl: TimeProjection, Q: np.ndarray, t: float, tau: float,
             foot: np.ndarray | None, current: np.ndarray | None, search: bool,
             force: np.ndarray | None, a: float, cross: float = 0.0,
             side_step: bool | None = None) -> Plan:
        """``TimeProjection.plan`` for a stride that lands yawed by ``a`` [rad]: the time
        projection around the turning orbit, ``dU_tp = dU_a - K (E - E_a)``, the next error
        to approach its image ``A_a E + B_a dU_tp + c_a``, the planner taking the next
        error in the yawed frame (``threelp.stepping``) and capture stepping aiming at the
        turning orbit's capture offset at the landing."""
        g = ctrl.gait
        E_ref, dU_ref, A, B, c = self.reference(a)
        landing = self.AM @ E_ref + self.B8 @ dU_ref + self.end  # the orbit's, this frame
        u0 = dU_ref + ctrl.K @ E_ref  # the feedforward that acts with -K E
        tp = min(t, g.t_stride)
        G = ctrl.flow._map(tp)
        E = ctrl._project(ctrl._error(Q, tp, G), tp, foot, G, u0)
        dU_tp = u0 - ctrl.K @ E
        if t <= 0.0 and float(np.linalg.norm(ctrl.value @ (E - E_ref))) <= NEAR and \
                ctrl._within(dU_tp):
            return Plan(dU_tp, g.t_ss)  # on the turning orbit: its DLQR, exactly
        held = np.zeros(8) if current is None else current
        target = A @ E + B @ dU_tp + c
        planner = ctrl.planner
        plan, _, pen = planner.plan(Q, t, tau, held, target, dU_tp, False, force, a, landing,
                                    side_step=side_step)
        # (a swing that starts across the stance foot is not sent to capture stepping here
        # as in the straight walk, TimeProjection._plan: measured over the 72 pushed
        # turns, one more passed the stance foot, 19 mm beside it)
        if not (search and pen > LIMIT_TOLERANCE):
            return plan
        return planner.plan(Q, t, tau, held, target, dU_tp, True, force, a, landing,
                            cross, side_step)[0]
