"""Time-projection control (seed 001 sec. 3, DESIGN.md "Time-projection control").

Poincaré section at the start of each stride (double support begins).  The error

    E = [x1 - X2 (2), x1 - X3 (2), x1dot (2)] - (the same of the periodic gait)

(the feet are at rest when a stride starts, so ``X2dot`` of DESIGN.md's ``E`` is zero
there and is left out) evolves over a stride with a change ``dU`` of the inputs,
eqs. (11)–(14):

    E8[k+1] = A_hat E[k] + B_hat dU[k],   C_hat E8[k+1] = 0,

``E8`` adding the swing-foot velocity at touch-down, which ``C_hat`` sets to zero.  The
swing-hip ramps are eliminated by that constraint; DLQR (``threelp.dlqr``) runs on the
rest with state weights ``diag(1/h1^2 x4, 1/(h1 g) x2)`` and input weights
``1 / (M g)^2 * 10^input_cost`` on the swing-hip constants.

Inputs.  DESIGN.md lists the swing-hip torques only.  With them alone the walker fell
in 8 of the 12 acceptance pushes (50 N over a whole stride, four directions, three
timings) while the stride time was fixed, and with step timing and the swing hip's knot
it still falls on a 70 N push toward the stance foot that the ankle catches
(``tests/threelp/test_walker.py``), so the stance-ankle constant and ramp (CoP
modulation, seed 000 eq. (42)) are inputs too, weighted so that a CoP shift of a tenth
of the foot costs like a hip torque of ``M g x 0.1 m``, and bounded by the foot (the CoP
at both ends of single support within ``+-l/2`` sagittal, ``+-0.2 l`` lateral, as boxes
in the solve).  Sagittal inputs cost a tenth of lateral ones (``SAGITTAL_WEIGHT``): the
stride time is fixed, so a forward push must be met early.  ``ankle=False`` gives the
hip-only design of the paper.

Continuous time projection, eq. (18), at stride time ``t`` (``TimeProjection.plan``):

1. the measured pelvis error (``x1 - X3`` and ``x1dot``, 4 rows of ``e(t)``) is projected
   back through the closed-loop error flow ``e(t) = (A_e(t) - B_e(t) K) E`` to an
   equivalent stride-start error ``E`` (the trailing foot's start error is known);
   the time-projected correction is ``dU_tp = -K E``;
2. that correction assumed it had acted since the stride start; the inputs applied from
   now on are chosen so the next stride-start error is as close to the same ``A_cl E``
   as possible in the DARE value norm ``|.|_P``, staying as close to ``dU_tp`` as the
   DLQR input weights ask, with the CoP in the foot and the limits along the rest of
   the stride as soft constraints (``threelp.stepping``);
3. when a limit is in the way of that plan (by more than ``LIMIT_TOLERANCE``, about a
   centimetre), or the swing starts across the stance foot (after a crossed landing: it
   uncrosses timed, ``threelp.crossovers``), the landing time moves too: capture
   stepping over candidate single
   supports in ``[max(0.2 s, 0.5 t_ss), 1.5 t_ss]``, the swing foot landing where the
   pendulum's capture point will be less its nominal offset, inside the pendulum's
   capture region (``threelp.capturability``), and the same limits.

The walker feeds the planner the push its disturbance observer infers from the motion
(the difference between the measured state and the unpushed prediction since the last
update, exact for the linear model), expected to go on for a while of unknown length
(``threelp.expected_push``).  Without
disturbance since the stride start both steps are exact and give the discrete DLQR
correction; a stride that starts next to the orbit (``|E|_P <= NEAR``) takes it directly,
so undisturbed walking is exactly the DLQR walk of the gait.
"""

from __future__ import annotations

import math
import threading
from collections import OrderedDict
from dataclasses import dataclass, field

import numpy as np

from threelp.cop_box import CopBox
from threelp.dlqr import ControlError, dlqr
from threelp.errors import check_array, check_instance, check_range
from threelp.flow import StrideFlow, stride_flow
from threelp.gait import Gait
from threelp.least_squares import solve_or_lstsq
from threelp.stepping import StepPlanner, timing_window
from threelp.swing_knot import Plan
from threelp.symmetry import T

__all__ = ["ANKLE_COLUMNS", "HIP_COLUMNS", "INPUT_COST_RANGE", "M_E", "M_HAT", "ControlError",
           "TimeProjection", "mirror_Q", "mirror_R"]

# Rows of e = M_E Q: x1 - X2 (2), x1 - X3 (2), X2dot (2), x1dot (2).
M_E = np.zeros((8, 12))
M_E[0, 2] = M_E[1, 3] = M_E[2, 2] = M_E[3, 3] = 1.0
M_E[0, 0] = M_E[1, 1] = M_E[2, 4] = M_E[3, 5] = -1.0
M_E[4, 6] = M_E[5, 7] = M_E[6, 8] = M_E[7, 9] = 1.0
# M_HAT E (E = [x1 - X2, x1 - X3, x1dot]): the state perturbation with the stance foot fixed.
M_HAT = np.zeros((12, 6))
M_HAT[2, 2] = M_HAT[3, 3] = 1.0  # x1
M_HAT[0, 2] = M_HAT[1, 3] = 1.0  # X2 = x1 - (x1 - X2)
M_HAT[0, 0] = M_HAT[1, 1] = -1.0
M_HAT[8, 4] = M_HAT[9, 5] = 1.0  # x1dot
E_ROWS = (0, 1, 2, 3, 6, 7)  # E inside e (8)
O_E = np.diag([1.0, -1, 1, -1, 1, -1, 1, -1])
for _m in (M_E, M_HAT, O_E):
    _m.setflags(write=False)

_MIRROR_Q = np.array([1.0, -1] * 6)
_MIRROR_R = np.array([1.0, -1, 1, -1, 1, -1, 1, -1, 1, -1, 1, -1, -1])


def mirror_Q(Q: np.ndarray) -> np.ndarray:
    """``y -> -y`` of a state (the other side's stride in the right-stance frame)."""
    return Q * _MIRROR_Q


def mirror_R(R: np.ndarray) -> np.ndarray:
    """Lateral entries and ``d`` negated."""
    return R * _MIRROR_R


# Sagittal inputs are cheaper than lateral ones: forward pushes must be met early (the
# stride time is fixed, so a late reaction runs out of step length), while aggressive
# lateral steps overshoot the 0.7 h1 width limit (tests/threelp/test_walker.py scans both).
SAGITTAL = [0, 2, 4, 6]
SAGITTAL_WEIGHT = 0.1
LATERAL = [1, 3, 5, 7]
LATERAL_WEIGHT = 1.0
INPUT_COST_RANGE = (-4.0, 4.0)  # log10 of the input weights' scale
NEAR = 1e-3  # |E|_P below which a stride starts with the discrete DLQR correction
LIMIT_TOLERANCE = 100.0  # penalty of a plan (a limit missed by ~1 cm) that calls for stepping
_L = O_E @ M_E @ T  # stride-end state -> next stride-start error rows (8 x 12)
_ROWS6 = [0, 1, 2, 3, 6, 7]
HIP_COLUMNS = (0, 1, 4, 5)  # U_h sag, U_h lat, V_h sag, V_h lat inside R
ANKLE_COLUMNS = (2, 3, 6, 7)  # U_a sag, U_a lat, V_a sag, V_a lat
_FREE = (0, 1, 2, 3, 6, 7)  # inputs left after the landing constraint fixes V_h
_NM = np.zeros((6, 4))  # E from the unknown pelvis error [dx1 (2), dx1dot (2)]
_NM[0, 0] = _NM[1, 1] = _NM[2, 0] = _NM[3, 1] = _NM[4, 2] = _NM[5, 3] = 1.0
_COM_ROWS = [2, 3, 6, 7]
_ME_COM = M_E[_COM_ROWS]


DESIGN_CACHE = 32  # designs kept (least recently used dropped), keyed by gait serial
_DESIGNS: OrderedDict[tuple[int, float, bool], tuple[TimeProjection | None,
                                                     ControlError | None]] = OrderedDict()
_DESIGN_LOCK = threading.Lock()


@dataclass(frozen=True)
class TimeProjection(CopBox):
    """DLQR gains and time projection of a periodic ``gait`` (right-stance frame).

    ``K`` (8 x 6) maps ``E`` to corrections of all eight ``U, V`` entries of ``R``
    (``dR[:8] = -K E``); with ``ankle=False`` its ankle rows are zero.
    """

    gait: Gait
    input_cost: float
    ankle: bool
    K: np.ndarray = field(repr=False)
    A_cl: np.ndarray = field(repr=False)  # closed-loop stride map of E (6 x 6)
    weights: np.ndarray = field(repr=False)  # (8,) rows of e
    input_weights: np.ndarray = field(repr=False)  # (8,) DLQR weights of dR[:8]
    A_hat: np.ndarray = field(repr=False)  # (8, 6)
    B_hat: np.ndarray = field(repr=False)  # (8, 8)
    value: np.ndarray = field(repr=False)  # (6, 6) upper Cholesky factor of the DARE P
    cop_limits: tuple[float, float] | None = None  # ankle torque bounds [N m] (sag, lat)

    @classmethod
    def design(cls, gait: Gait, input_cost: float = 0.0, *, ankle: bool = True
               ) -> TimeProjection:
        """Solve the constrained DLQR of eqs. (13)–(14) for ``gait`` (``input_cost`` -4..4).

        Memoized per gait (``Gait.serial``) and cost: the app that checks a setting
        and the walker that takes it share one design.  Raises ``ControlError`` when there
        is no stabilizing design, including the numerical failures of its solves."""
        check_instance("gait", gait, Gait)
        input_cost = check_range("input_cost", input_cost, *INPUT_COST_RANGE, "log10")
        check_instance("ankle", ankle, (bool, np.bool_))
        key = (gait.serial, input_cost, bool(ankle))
        with _DESIGN_LOCK:
            hit = _DESIGNS.get(key)
            if hit is not None:
                _DESIGNS.move_to_end(key)
        if hit is None:
            try:
                hit = (cls._design(gait, input_cost, bool(ankle)), None)
            except ControlError as err:
                hit = (None, err)
            except (ArithmeticError, ValueError) as err:  # LinAlgError is a ValueError
                hit = (None, ControlError(f"no stabilizing controller for this gait: {err}"))
            with _DESIGN_LOCK:
                _DESIGNS[key] = hit
                while len(_DESIGNS) > DESIGN_CACHE:
                    _DESIGNS.popitem(last=False)
        if hit[1] is not None:
            raise hit[1].with_traceback(None)
        return hit[0]

    @classmethod
    def _design(cls, gait: Gait, input_cost: float, ankle: bool) -> TimeProjection:
        model = gait.model
        h1, g, mass = model.body.h1, model.gravity, model.body.mass
        flow = stride_flow(model, gait.t_ds, gait.t_ss)
        A, B, _ = flow.transition(gait.t_stride)
        A_hat = O_E @ M_E @ T @ A @ M_HAT  # (8, 6)
        B_hat = O_E @ M_E @ T @ B[:, :8]  # (8, 8): all U, V entries
        C_hat = np.zeros((2, 8))
        C_hat[0, 4] = C_hat[1, 5] = 1.0
        free = list(_FREE) if ankle else [0, 1]
        BF, BV = B_hat[:, free], B_hat[:, [4, 5]]
        G = C_hat @ BV
        if abs(np.linalg.det(G)) < 1e-14 * max(1.0, np.abs(G).max()) ** 2:
            raise ControlError("swing-hip ramps cannot stop the swing foot for this gait")
        Gi = np.linalg.inv(G)
        At = A_hat - BV @ Gi @ C_hat @ A_hat
        Bt = BF - BV @ Gi @ C_hat @ BF
        rows = list(E_ROWS)
        Q = np.diag([1 / h1**2] * 4 + [1 / (h1 * g)] * 2)
        scale = 10.0**input_cost
        hip_w = 1.0 / (mass * g) ** 2
        cop = 0.1 * model.body.foot_length  # CoP shift [m] that costs like M g x 0.1 m
        ankle_w = 1.0 / (model.normal_load * cop / 0.1) ** 2
        wts = np.array([hip_w, hip_w, ankle_w, ankle_w, hip_w, hip_w, ankle_w, ankle_w])
        wts[SAGITTAL] *= SAGITTAL_WEIGHT
        wts[LATERAL] *= LATERAL_WEIGHT
        Rw = np.diag(wts[free]) * scale
        KF, P, _ = dlqr(At[rows], Bt[rows], Q, Rw)
        KV = Gi @ C_hat @ (A_hat - BF @ KF)
        K = np.zeros((8, 6))
        K[free] = KF
        K[[4, 5]] = KV
        A_cl = (At - Bt @ KF)[rows]
        w = np.array([1 / h1] * 4 + [1 / math.sqrt(h1 * g)] * 4)
        value = np.linalg.cholesky(0.5 * (P + P.T)).T  # E' P E = |value E|^2
        for a in (K, A_cl, w, A_hat, B_hat, value):
            a.setflags(write=False)
        N, L = model.normal_load, model.body.foot_length
        limits = (0.5 * L * N, 0.2 * L * N) if ankle else None
        return cls(gait, input_cost, ankle, K, A_cl, w, wts * scale, A_hat, B_hat, value,
                   limits)

    @property
    def flow(self) -> StrideFlow:
        """The gait's stride flow (nominal timing)."""
        f = self.__dict__.get("_flow")
        if f is None:
            f = self.__dict__["_flow"] = stride_flow(self.gait.model, self.gait.t_ds,
                                                     self.gait.t_ss)
        return f

    @property
    def planner(self) -> StepPlanner:
        """The landing-time and input search (``threelp.stepping``), built on first use."""
        p = self.__dict__.get("_planner")
        if p is None:
            p = self.__dict__["_planner"] = StepPlanner(self, _L[_ROWS6])
        return p

    @property
    def turns(self) -> TurnMaps:  # noqa: F821
        """The turning orbits and their stride maps (``threelp.turning``), on first use."""
        p = self.__dict__.get("_turns")
        if p is None:
            from threelp.turning import TurnMaps
            p = self.__dict__["_turns"] = TurnMaps(self)
        return p

    def eigenvalues(self) -> np.ndarray:
        """Closed-loop stride-map eigenvalues (all strictly inside the unit circle)."""
        return np.linalg.eigvals(self.A_cl)

    def discrete(self, E: np.ndarray) -> np.ndarray:
        """The discrete DLQR correction ``dR[:8] = -K E`` at the stride start."""
        return -self.K @ check_array("E", E, shape=(6,))

    def _t(self, t: float) -> float:
        return check_range("t", t, 0.0, self.gait.t_stride * (1 + 1e-12), "s")

    def error(self, Q: np.ndarray, t: float) -> np.ndarray:
        """``e(t) = M_e (Q - Qbar(t))`` (8) of a right-stance-frame state ``Q`` at stride time t."""
        return self._error(check_array("Q", Q, shape=(12,)), self._t(t))

    def _error(self, Q: np.ndarray, t: float, G: np.ndarray | None = None) -> np.ndarray:
        if G is None:
            G = self.flow._map(t)
        ybar = self.__dict__.get("_ybar")
        if ybar is None:
            ybar = self.__dict__["_ybar"] = np.concatenate([self.gait.Q0, self.gait.R, [1.0]])
        return M_E @ (Q - G @ ybar)

    def project(self, e: np.ndarray, t: float, foot: np.ndarray | None = None) -> np.ndarray:
        """Equivalent stride-start error ``E`` (6) of the measured ``e`` (8) at time ``t``.

        ``foot`` is the trailing foot's error ``X2 - X3`` at the stride start (default
        zero); the pelvis part of ``E`` solves the pelvis rows of ``e(t)``, eq. (18).
        """
        e = check_array("e", e, shape=(8,))
        foot = None if foot is None else check_array("foot", foot, shape=(2,))
        return self._project(e, self._t(t), foot)

    def _project(self, e: np.ndarray, t: float, foot: np.ndarray | None,
                 G: np.ndarray | None = None, u0: np.ndarray | None = None) -> np.ndarray:
        """(``u0``: a feedforward that acted with ``-K E`` since the stride start.)"""
        if G is None:
            G = self.flow._map(t)
        Phi = _ME_COM @ (G[:, :12] @ M_HAT - G[:, 12:20] @ self.K)  # (4, 6)
        Ek = np.zeros(6)
        if foot is not None:
            Ek[0:2] = -foot
        A = Phi @ _NM
        rhs = e[_COM_ROWS] - Phi @ Ek
        if u0 is not None:
            rhs = rhs - _ME_COM @ G[:, 12:20] @ u0
        u = solve_or_lstsq(A, rhs)  # no pelvis authority left: least squares
        return Ek + _NM @ u

    def correction(self, Q: np.ndarray, t: float, foot: np.ndarray | None = None,
                   current: np.ndarray | None = None) -> np.ndarray:
        """Correction ``dR[:8]`` [N m] of ``U, V`` from stride time ``t`` [s] on, landing at
        the gait's own time (``plan`` without the timing search)."""
        return self.plan(Q, t, foot=foot, current=current, search=False)[0]

    def plan(self, Q: np.ndarray, t: float, tau: float | None = None,
             foot: np.ndarray | None = None, current: np.ndarray | None = None,
             search: bool = True) -> Plan:
        """``Plan(dR[:8] [N m], tau [s], knot, cross)``: the correction from stride time
        ``t`` on, the single-support duration to land after (module docstring,
        ``threelp.stepping``), the swing hip's knot (``threelp.swing_knot``; ``None``
        unless capture stepping bends the hip torque: from ``knot.s`` on the correction is
        ``knot.after(dU, tau)``) and whether the landing is a crossover (+1 / -1 clear
        ahead / behind the stance foot, 0 not).

        ``Q`` is the measured state (right-stance frame), ``tau`` the single support
        planned so far (default the gait's), ``foot`` the trailing foot's stride-start
        error, ``current`` the correction in force (the hip part is kept once the swing
        has no time left to move the landing).  ``search`` lets the landing time move
        when a limit is in the way."""
        Q = check_array("Q", Q, shape=(12,))
        g = self.gait
        lo_t, hi_t = timing_window(g.model.body.h1, g.model.gravity, g.t_ss)
        tau = g.t_ss if tau is None else check_range("tau", tau, min(lo_t, g.t_ss),
                                                    max(hi_t, g.t_ss), "s")
        t = check_range("t", t, 0.0, g.t_ds + tau, "s")
        foot = None if foot is None else check_array("foot", foot, shape=(2,))
        current = None if current is None else check_array("current", current, shape=(8,))
        check_instance("search", search, (bool, np.bool_))
        return self._plan(Q, t, tau, foot, current, bool(search))

    def _plan(self, Q: np.ndarray, t: float, tau: float, foot: np.ndarray | None,
              current: np.ndarray | None, search: bool, force: np.ndarray | None = None,
              turn: float = 0.0, cross: float = 0.0, side_step: bool | None = None
              ) -> Plan:
        if turn != 0.0:  # the frame yaws at the landing: around the turning orbit
            return self.turns.plan(self, Q, t, tau, foot, current, search, force, turn,
                                   cross, side_step)
        g = self.gait
        tp = min(t, g.t_stride)  # the nominal orbit ends there: project from its end
        G = self.flow._map(tp)
        E = self._project(self._error(Q, tp, G), tp, foot, G)
        dU_tp = -self.K @ E
        if t <= 0.0 and float(np.linalg.norm(self.value @ E)) <= NEAR and \
                self._within(dU_tp):
            return Plan(dU_tp, g.t_ss)  # next to the orbit: the discrete DLQR, exactly
        held = np.zeros(8) if current is None else current
        target = self.A_cl @ E
        # time projection at the planned landing, unless a limit is in the way
        plan, _, pen = self.planner.plan(Q, t, tau, held, target, dU_tp, False, force, turn,
                                         side_step=side_step)
        if not (search and (pen > LIMIT_TOLERANCE or self.planner.starts_across(Q))):
            return plan
        # pushed, or a limit in the way: capture stepping with the landing time free
        return self.planner.plan(Q, t, tau, held, target, dU_tp, True, force, turn,
                                 cross=cross, side_step=side_step)[0]

    def _layout(self, hip_free: bool, knot: bool = False
                ) -> tuple[list[int], np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
        """Free inputs, the map S from the solve's variables to them, their input-weight
        roots and box bounds (cached per design); ``knot`` adds the swing hip's second
        ramp ``W`` (entries 8, 9 after ``dR[:8]``; a torque [N m] reached at the landing,
        weighted as the hip constants at an input cost of at least 0: the hip ramps'
        weight is zero, they are spent on the landing velocity)."""
        cache = self.__dict__.setdefault("_layouts", {})
        key = (hip_free, knot)
        if key not in cache:
            free = ([0, 1] if hip_free else []) + ([2, 3, 6, 7] if self.ankle else []) + \
                ([8, 9] if knot else [])
            # Ankle variables: the CoP corrections at the start (U_a) and the end
            # (U_a + V_a) of single support, so the foot bounds on both are boxes.
            S = np.eye(len(free))
            if self.ankle:
                for c0, c1 in ((2, 6), (3, 7)):
                    S[free.index(c1), free.index(c0)] = -1.0
            # W moves the swing's path with the landing held: only its own weight fixes
            # it, so it costs at least a hip torque at input cost 0 (cheaper, the solve
            # is singular in that direction)
            floor = 10.0 ** (max(self.input_cost, 0.0) - self.input_cost)
            weights = np.concatenate([self.input_weights, floor * self.input_weights[0:2]])
            rw = np.sqrt(weights[free])
            lo, hi = self._bounds(free)
            cache[key] = (free, S, rw, lo, hi)
        return cache[key]
