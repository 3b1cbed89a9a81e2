"""Step timing and foothold adaptation: the time-projection correction with a free landing.

After a disturbance the current single support may end earlier or later than the gait's
``t_ss``, and the swing foot lands elsewhere: the planner picks the landing time ``tau`` and
the inputs from now on by one small optimization per candidate ``tau``.

Flows for another single-support duration stay closed form (``threelp.landing_maps``: the
unit stride's flow with the ramps over ``tau``); all candidates and their constraint
samples are one batch of basis evaluations.

For each candidate ``tau`` (a grid over ``[max(MIN_SWING, 0.5 t_ss, s + MIN_REMAINING),
1.5 t_ss]``, the current plan and the nominal ``t_ss``), with the inputs ``u`` affine in
the free variables ``z`` (swing-hip constants, stance CoP at both ends of single support;
the swing-hip ramps keep the landing velocity zero; in capture stepping also the ramp
``W`` of the swing hip's knot, ``threelp.swing_knot``, so the swing can go around the
stance foot), one of two objectives:

- time projection (``threelp.control``; the landing time held):
  ``|P^(1/2) (E'(z) - A_cl E)|^2 + |r (u(z) - u_tp)|^2``, the next stride-start error
  ``E'`` as close to the DLQR's ``A_cl E`` as the input weights ``r`` allow;
- capture stepping (the landing time free): ``|c (b(tau, z) - b_nom)|^2 / h1^2`` plus a
  small share (``REGULARIZE``) of the first objective, ``b`` the capture point of the
  pendulum (pelvis + velocity / w) from the landing foot at the landing and ``b_nom``
  its value on the gait (Khadiv et al.'s DCM offset); plus ``c_tau ((tau - t_ss) /
  t_ss)^2``;

plus ``rho sum w_i max(0, g_i)^2`` over the soft constraints ``g <= 0`` sampled along the
rest of the stride (``SAMPLES``; the rows, bounds and weights: ``threelp.step_limits``).
A push seen now is expected to go on for a while of unknown length: the states are the
maps' with the expected force (``threelp.expected_push``).

The sagittal position of the landing decides whether the feet may cross (a foot length
clear of the stance foot), which the convex QP cannot choose by itself; so capture
stepping solves every landing time three times: free, landing at least a foot length
ahead of the stance foot, and at least a foot length behind it (a crossover in front
or behind, where the legs do not collide); with the knot also as the timed
crossovers of ``threelp.crossovers`` (crossing, or uncrossing a swing that starts across,
at a given share of the single support, the no-crossing rows by the sample's time); a
crossover is taken only when the best free landing meets a limit (penalty above
``crossovers.CROSSOVER_PENALTY``).  A push the planner first
meets late in the single support (past ``SIDE_STEP_SHARE`` of ``t_ss``; decided at the
stride's first capture plan and held for the stride, ``Plan.side_step``) is caught with a
side-step: the free landing stays on its own side of the stance foot, and a crossover is
taken only where the side-step would break a fall limit, the limits that are not a fall
(the capture region, the CoP box) counted at ``SIDE_STEP_SOFT`` toward the threshold.
Late in the swing a crossover needs the longest swing to go around the stance foot, and
the legs are left crossed for the next step: measured on the default walk, 0.2 s pushes
toward the stance foot at 60 % of the stride fell at 20-26 and 28 N s (crossed landings
after 1.15-1.5 t_ss) while 27 and 29-42 N s were caught; with the side-step every push up
to 42 N s is caught, and the other cells, the 36 acceptance pushes and the 72 pushed turns are
as before (the share anywhere in 0.3-0.5 t_ss gives the same).

All candidates are solved together: a batched semismooth Newton iteration on the active
constraints (each pass one small linear solve per candidate, ``QP_PASSES`` at most: fewer
left the active sets unsettled, and the plan, the feet and the ground forces jumped from
frame to frame under a push). The least cost wins, but the landing time planned so far
stays unless another is better by ``HOLD``, and a capture plan that would fall between
the constraint samples gives way to the next (``threelp.plan_choice``).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from threelp import crossovers
from threelp.capturability import MIN_SWING, TIMING_RANGE, timing_window
from threelp.expected_push import expected_states
from threelp.landing_maps import LandingMaps, sample_elapsed
from threelp.least_squares import solve_or_lstsq
from threelp.plan_choice import Candidates, PlanChoice
from threelp.step_limits import AHEAD, FALL_WEIGHT, PENALTY, SAMPLE_REACH, SIDE, StepLimits
from threelp.swing_knot import LATE_SHARE, Plan, knot_times
from threelp.yaw import landing_map

if TYPE_CHECKING:
    from threelp.control import TimeProjection

__all__ = ["MIN_REMAINING", "MIN_SWING", "TIMING_RANGE", "StepPlanner", "timing_window"]

MIN_REMAINING = 0.2  # share of t_ss: the least time left to move a landing
TIMING_WEIGHT = 1e-3  # c_tau
CAPTURE_WEIGHT = 10.0  # c: capture-point offset per h1 against the value norm
REGULARIZE = 0.3  # share of the time-projection objective kept in capture stepping
CANDIDATES = 9  # grid points of the landing time
QP_PASSES = 20  # semismooth Newton passes on the soft constraints' active sets
LINE_SEARCH = 6  # step halvings of a pass that would raise the penalized objective
SIDE_STEP_SHARE = 0.4  # share of t_ss: a push first met later than this is side-stepped
SIDE_STEP_SOFT = 0.1  # ... where the limits that are not a fall count this share
SAMPLES = 8  # constraint samples per candidate (the last is the landing)


class StepPlanner(StepLimits, LandingMaps, PlanChoice):
    """The landing-time and input search of one ``TimeProjection`` (right-stance frame)."""

    def __init__(self, ctrl: TimeProjection, next_error: np.ndarray) -> None:
        g = ctrl.gait
        m = g.model
        # what the planner needs from its controller, held directly (no reference back:
        # the controller keeps its planner, and a cycle would outlive the design caches)
        self.R = g.R
        self.value = ctrl.value
        self.layouts = {hip: ctrl._layout(hip) for hip in (True, False)}
        self.layouts["knot"] = ctrl._layout(True, knot=True)
        self.t_ds, self.t_ss = g.t_ds, g.t_ss
        self._init_maps(m, ctrl.flow.ds)
        self.end = g.state(g.t_stride)
        self.L = next_error  # (6, 12): stride-end state -> next stride-start error E
        self.window = timing_window(m.body.h1, m.gravity, g.t_ss)
        self.r_min = MIN_REMAINING * g.t_ss
        self._init_limits(g)

    def plan(self, Q: np.ndarray, t: float, tau: float, current: np.ndarray,
             target: np.ndarray, anchor: np.ndarray, search: bool,
             force: np.ndarray | None = None, turn: float = 0.0,
             landing: np.ndarray | None = None, cross: float = 0.0,
             side_step: bool | None = None) -> tuple[Plan, float, float]:
        """``(Plan, J, penalty)``: the inputs from stride time ``t`` on, the landing time and
        (capture stepping) the swing hip's knot (``threelp.swing_knot``).

        ``tau`` is the single-support duration planned so far, ``current`` the correction
        in force, ``target`` the next stride-start error to approach (``A_cl E``) and
        ``anchor`` the inputs to stay near (``u_tp``); ``search`` tries other landing times.
        ``turn`` [rad]: the next frame's yaw at the landing; ``landing`` (12): the reference
        orbit's landing state in this frame (the turning orbit's; ``None``: the gait's),
        whose capture offset capture stepping aims at; ``cross``: the crossover planned so
        far (``Plan.cross``); ``side_step``: whether this stride side-steps (``Plan.side_step``;
        ``None``: not decided yet, the first capture plan decides)."""
        s0 = max(t - self.t_ds, 0.0)
        late = tau - s0 < self.r_min or s0 > LATE_SHARE * tau
        if search and not late and side_step is None:  # the push met now: early or late
            side_step = s0 > SIDE_STEP_SHARE * self.t_ss
        if late or not search:
            taus = np.array([tau])
        else:
            lo, hi = max(self.window[0], s0 + self.r_min), self.window[1]
            grid = np.linspace(lo, hi, CANDIDATES) if hi > lo else np.array([lo])
            extra = [v for v in (tau, self.t_ss) if lo <= v <= hi]
            taus = np.unique(np.concatenate([grid, extra]))
        # capture stepping: the swing hip may bend once, turning too (with the timed
        # crossovers of threelp.crossovers: measured over the 72 pushed turns at 0.98 / 1 /
        # 1.02 x their force, with the push planned to last until the landing: 1 falls at
        # its force against 7 without the knot, 10 are not robust against 21 (8 with the
        # expected push); before the timed crossovers the knot while turning left more
        # swings across the stance foot)
        knot = search and not late
        if knot:
            knots = knot_times(s0, taus, self.r_min)
            maps = (*self.knot_maps(t, taus, SAMPLES, knots), knots)
        else:
            maps = (self.maps(t, taus, SAMPLES), None, None)
        # the states without correction, once per landing time (every variant shares them)
        maps = (*maps, expected_states(self, maps[0], self._start(Q, force), t, taus, force))
        rows = self._landing_rows(turn, landing)
        # side-stepping, the free landing stays on its own side (held crossovers cross)
        own = bool(side_step) and (knot or cross == 0.0)
        args = (maps, Q, t, s0, late, search, knot, current, target, anchor, force, rows, own)
        if not knot:
            return self._select(self._candidates(taus, None, False, *args), tau, cross,
                                current, side_step)
        # each landing time also as the crossovers clear of the foot, solved only where
        # the free landing meets a limit (the only case a crossover is taken in); a swing
        # that starts across the stance foot uncrosses timed (crossovers.variants)
        walk = float(np.sign(self.end @ AHEAD)) or 1.0
        codes, across = crossovers.variants(walk, Q, self.own_across)
        c = self._candidates(taus, codes if across else codes[:1], across, *args)
        if not across and crossovers.wanted(c.J, c.pen, c.fall,
                                            SIDE_STEP_SOFT if side_step else 1.0):
            c = Candidates(*(None if a is None else np.concatenate([a, b])
                              for a, b in zip(c, self._candidates(taus, codes[1:], across,
                                                                  *args), strict=True)))
        return self._select(c, tau, cross, current, side_step,
                            lambda i: self._walks_clear(c, i, t, Q, force))

    def starts_across(self, Q: np.ndarray) -> bool:
        """Whether the swing of the state ``Q`` (12, right-stance frame) starts across the
        stance foot, farther than the gait's own (``crossovers.starts_across``): capture
        stepping plans its uncrossing (timed) whether or not a limit is in the way."""
        return crossovers.starts_across(Q, self.own_across)

    def _start(self, Q: np.ndarray, force: np.ndarray | None) -> np.ndarray:
        """``y0`` (26) the flows map: the state ``Q``, the gait's inputs and the push
        ``force`` [N] seen now (as if to the landing: ``expected_push`` ends it)."""
        y0 = np.concatenate([Q, self.R, [1.0]])
        if force is not None:
            y0[20:22] += force
        return y0

    def _candidates(self, taus: np.ndarray, codes: list[float] | None, across: bool,
                    maps: tuple[np.ndarray, np.ndarray | None, np.ndarray | None,
                                np.ndarray],
                    Q: np.ndarray, t: float, s0: float, late: bool, search: bool, knot: bool,
                    current: np.ndarray, target: np.ndarray, anchor: np.ndarray,
                    force: np.ndarray | None,
                    rows: tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray],
                    own_side: bool = False) -> Candidates:
        """Every landing time ``taus`` as each crossover code of ``codes`` (``None``: none;
        ``threelp.crossovers``, the swing starting ``across`` the stance foot or not),
        solved from the landing ``maps`` ``(Phi, Pw, knots, q0)`` (``knot_maps`` or
        ``maps``, and the states they take the start to with the expected push, ``q0``);
        ``own_side``: the free landing on its own side of the stance foot."""
        Phi, Pw, knots, q0 = maps  # q0 (n, k, 12)
        crossing = guards = None
        if codes is not None:
            n = len(taus)
            taus, Phi = np.tile(taus, len(codes)), np.concatenate([Phi] * len(codes))
            q0 = np.concatenate([q0] * len(codes))
            if knot:
                knots = np.tile(knots, len(codes))
                Pw = np.concatenate([Pw] * len(codes))
            crossing = np.repeat(np.asarray(codes, dtype=float), n)
            t_cross = crossovers.share(crossing) * taus
            if t_cross.any():
                guards = crossovers.guards(s0 + sample_elapsed(s0, taus, SAMPLES), t_cross,
                                           across)
        Qu = Phi[:, :, :, 12:20]  # (n, k, 12, 8)
        if knot:  # and the knot's ramp W: u = [dR[:8], W]
            Qu = np.concatenate([Qu, Pw], axis=3)
            anchor = np.concatenate([anchor, np.zeros(2)])
        free, S, rw, lo_z, hi_z = self.layouts["knot" if knot else not late]
        u0, Uz, ok = self._inputs(q0[:, -1], Qu[:, -1], free, S, late, current)
        z, J, pen, fall = self._solve(q0, Qu, u0, Uz, S, rw, lo_z, hi_z, free, target,
                                      anchor, force, search, rows, crossing,
                                      float(SIDE @ Q) if knot else None, own_side, guards)
        J = J + TIMING_WEIGHT * ((taus - self.t_ss) / self.t_ss) ** 2
        J[~ok] = np.inf
        return Candidates(taus, knots if knot else None, crossing, u0, Uz, z, J, pen, fall)

    def _landing_rows(self, turn: float, landing: np.ndarray | None
                      ) -> tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray]:
        """``(L, L end, Cc, b_nom)``: the next stride-start error and the capture rows of
        the landing state, taken in the next stride's frame yawed by ``turn`` [rad]
        (coordinates rotated by ``turn``, ``threelp.turning``), and the capture offset
        (2) [m] of the reference ``landing`` there; ``L end`` is ``None`` without a turn
        (the straight walk's arithmetic, bit for bit)."""
        if turn == 0.0:
            return self.L, None, self.Cc, self.b_nom
        P = landing_map(turn)
        Cc = self.Cc @ P
        ref = self.end if landing is None else landing
        return self.L @ P, self.L @ self.end, Cc, (Cc[[0, 2]] * self.h1) @ ref

    def _inputs(self, qL: np.ndarray, QuL: np.ndarray, free: list[int], S: np.ndarray,
                late: bool, current: np.ndarray
                ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``u = u0 + Uz z`` per candidate ((n, 8), (n, 8, nz)): the free variables placed,
        the swing-hip ramps solving the zero landing velocity (or, late, the hip correction
        in force held); and which candidates could do so."""
        n, nu = len(qL), QuL.shape[-1]
        u0 = np.zeros((n, nu))
        Uz = np.zeros((n, nu, len(free)))
        Uz[:, free] = S
        ok = np.ones(n, dtype=bool)
        if late:
            u0[:, [0, 1, 4, 5]] = current[[0, 1, 4, 5]]
            return u0, Uz, ok
        G = QuL[:, 6:8, 4:6]
        det = G[:, 0, 0] * G[:, 1, 1] - G[:, 0, 1] * G[:, 1, 0]
        ok = np.abs(det) > 1e-12 * np.maximum(1.0, np.abs(G).max(axis=(1, 2))) ** 2
        G = np.where(ok[:, None, None], G, np.eye(2))
        Gi = np.linalg.inv(G)
        u0[:, 4:6] = -np.einsum("nij,nj->ni", Gi, qL[:, 6:8])
        Uz[:, 4:6] = -Gi @ (QuL[:, 6:8][:, :, free] @ S)
        return u0, Uz, ok

    def _solve(self, q0: np.ndarray, Qu: np.ndarray, u0: np.ndarray, Uz: np.ndarray,
               S: np.ndarray, rw: np.ndarray, lo: np.ndarray, hi: np.ndarray,
               free: list[int], target: np.ndarray, anchor: np.ndarray,
               force: np.ndarray | None, capture: bool,
               rows: tuple[np.ndarray, np.ndarray | None, np.ndarray, np.ndarray],
               crossing: np.ndarray | None = None, start: float | None = None,
               own_side: bool = False, guards: np.ndarray | None = None
               ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """The penalized QPs of all candidates at once (``q0`` (n, k, 12), ``Qu``
        (n, k, 12, 8)): ``(z (n, nz), J (n,), penalty (n,), its fall-limit part (n,))``."""
        qz = Qu @ Uz[:, None]  # (n, k, 12, nz)
        qc = q0 + (Qu @ u0[:, None, :, None])[..., 0]  # (n, k, 12)
        n, _, _, nz = qz.shape
        V = self.value
        L, a0, Cc, b_nom = rows  # the landing rows in the next stride's frame
        a = qc[:, -1] @ L.T - a0 if a0 is not None else (qc[:, -1] - self.end) @ L.T  # (n, 6)
        if nz == 0:  # nothing left to choose (hip-only design, late in the swing)
            r = (target - a) @ V.T
            return np.zeros((n, 0)), np.einsum("ni,ni->n", r, r), np.zeros(n), np.zeros(n)
        B = L @ qz[:, -1]  # (n, 6, nz)
        RS = rw[:, None] * S
        if capture:  # land where the capture point goes, less the nominal offset (DCM)
            Cb = Cc[[0, 2]] * self.h1
            A1 = np.concatenate([CAPTURE_WEIGHT / self.h1 * (Cb @ qz[:, -1]),
                                 REGULARIZE * (V @ B),
                                 np.broadcast_to(REGULARIZE * RS, (n, *RS.shape))], axis=1)
            b1 = np.concatenate([CAPTURE_WEIGHT / self.h1 * (b_nom - qc[:, -1] @ Cb.T),
                                 REGULARIZE * (target - a) @ V.T,
                                 np.broadcast_to(REGULARIZE * rw * anchor[free], (n, nz))],
                                axis=1)
        else:
            A1 = np.concatenate([V @ B, np.broadcast_to(RS, (n, *RS.shape))], axis=1)
            b1 = np.concatenate([(target - a) @ V.T,
                                 np.broadcast_to(rw * anchor[free], (n, nz))], axis=1)
        clear = None if guards is None else crossovers.clear_rows(guards)
        G, h, wt, side = self._constraints(qc, qz, lo, hi, force, Cc, crossing, start,
                                           own_side, clear)
        return self._minimize(A1, b1, G, h, wt, side, qc @ AHEAD, AHEAD @ qz, a0 is not None,
                              guards)

    def _minimize(self, A1: np.ndarray, b1: np.ndarray, G: np.ndarray, h: np.ndarray,
                  wt: np.ndarray, side: np.ndarray, ahead: np.ndarray, ahead_z: np.ndarray,
                  turning: bool, guards: np.ndarray | None = None
                  ) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """``min |A1 z - b1|^2 + rho sum w max(0, G z - h)^2`` per candidate by the
        semismooth Newton passes on the active rows (module docstring); the no-crossing
        rows ``side`` count only where the swing foot (``ahead`` (n, k) + ``ahead_z`` z
        ahead of the stance foot) overlaps it, or, for timed crossovers, where their
        ``guards`` (n, k) say so (``threelp.crossovers``).  ``(z (n, nz), J (n,),
        penalty (n,), its part from the rows that are a fall (n,))``."""
        A1t = A1.transpose(0, 2, 1)
        H0 = 2.0 * (A1t @ A1)
        f0 = 2.0 * (A1t @ b1[..., None])
        z = solve_or_lstsq(H0, f0)  # (n, nz, 1)
        Gt = G.transpose(0, 2, 1)

        def merit(z: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
            """The penalized objective (n,) at ``z`` and the rows enabled there (the
            feet must not cross where they overlap sagittally, a foot length)."""
            en = np.ones(h.shape, dtype=bool)
            en[:, side] = np.abs(ahead + (ahead_z @ z)[..., 0]) < SAMPLE_REACH * self.clear
            if guards is not None:  # timed crossovers: by the sample's time
                en[:, side] = np.where(guards == crossovers.GUARDED, en[:, side],
                                       (guards & crossovers.OWN) > 0)
            v = np.maximum((G @ z)[..., 0] - h, 0.0) * en
            r = (A1 @ z)[..., 0] - b1
            return np.sum(r * r, axis=1) + PENALTY * ((v * v) @ wt), en

        J, enabled = merit(z)
        active = None
        for _ in range(QP_PASSES):
            new = ((G @ z)[..., 0] > h) & enabled
            used = enabled  # the straight walk's penalty counts the rows enabled here
            if active is not None and np.array_equal(new, active):
                break
            active = new
            Wa = (2.0 * PENALTY * wt) * active  # (n, m)
            GW = Gt * Wa[:, None, :]
            z_new = solve_or_lstsq(H0 + GW @ G, f0 + GW @ h[..., None])
            if turning:  # with a turn the passes search along the step (cannot cycle)
                z, J, enabled = self._line_search(merit, z, z_new - z, J)
            else:  # straight: the full step, as the walker always took it
                z = z_new
                enabled = merit(z)[1]
        v = np.maximum((G @ z)[..., 0] - h, 0.0) * (enabled if turning else used)
        pen = PENALTY * ((v * v) @ wt)
        fall = PENALTY * ((v * v) @ np.where(wt >= FALL_WEIGHT, wt, 0.0))
        r = (A1 @ z)[..., 0] - b1
        return z[..., 0], np.sum(r * r, axis=1) + pen, pen, fall

    @staticmethod
    def _line_search(merit, z: np.ndarray, step: np.ndarray, J: np.ndarray
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The Newton step of each candidate where it lowers the penalized objective,
        else the step halved until it does (``LINE_SEARCH`` times at most; then the
        point stays): the active-set passes cannot cycle."""
        t = np.ones(len(z))
        z_new = z + step
        J_new, en = merit(z_new)
        for _ in range(LINE_SEARCH):
            worse = J_new > J
            if not worse.any():
                break
            t = np.where(worse, 0.5 * t, t)
            z_try = z + t[:, None, None] * step
            J_try, en_try = merit(z_try)
            z_new = np.where(worse[:, None, None], z_try, z_new)
            J_new = np.where(worse, J_try, J_new)
            en = np.where(worse[:, None], en_try, en)
        stay = J_new > J
        if stay.any():
            z_new = np.where(stay[:, None, None], z, z_new)
            J_new = np.where(stay, J, J_new)
            _, en_old = merit(z)
            en = np.where(stay[:, None], en_old, en)
        return z_new, J_new, en

