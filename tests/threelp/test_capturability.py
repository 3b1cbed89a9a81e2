"""The capturability bound (Koolen et al. 2012, with the double support's load transfer)
and the walker against it (issue 14)."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from threelp import GaitParameters
from threelp.capturability import (
    capturable,
    capture_regions,
    largest_push,
    limits,
    transfer_loss,
)
from threelp.errors import ParameterError

GAIT = GaitParameters().gait()
LIM = limits(GAIT, transfer=False)  # Koolen et al.'s model: the load moves at the landing
RAMP = limits(GAIT)  # the walker's: the load moves over double support


def test_sagittal_region_is_koolens_infinite_step_distance() -> None:
    """Oracle (instant load transfer): the fixed point of Koolen's recursion
    ``d_N = (d_(N-1) + l - p) r + p``, ``d_inf = (p + (l - p) r) / (1 - r)``,
    ``r = e^(-w T)``, with the quickest stance and the longest step, for the (symmetric)
    sagittal axis."""
    r = math.exp(-LIM.w * LIM.T_lo)
    p = LIM.cop[0][1]
    d_inf = (p + (LIM.step_x - p) * r) / (1 - r)
    regions = capture_regions(LIM)
    assert regions[0, 0, 1] == pytest.approx(d_inf, rel=1e-9)
    assert regions[0, 1, 0] == pytest.approx(-d_inf, rel=1e-9)


def _stop(xi: float, side: int, steps: int) -> bool:
    """Independent 1-D lateral simulation of the capture point with the greedy strategy
    (CoP at the box edge toward the capture point, the quickest stance, the step that puts
    the next foot nearest to the capture point): does it end in the foot box?"""
    lo_p, hi_p = LIM.cop[1]
    offset = xi  # capture point from the stance foot
    for _ in range(steps):
        if lo_p <= offset <= hi_p:
            return True
        p = hi_p if offset > hi_p else lo_p
        offset = (offset - p) * math.exp(LIM.w * LIM.T_lo) + p
        d_lo, d_hi = (-LIM.cross, LIM.step_y) if side > 0 else (-LIM.step_y, LIM.cross)
        offset -= min(max(offset, d_lo), d_hi)  # the new foot as close as it may land
        side = -side
    return lo_p <= offset <= hi_p


def test_lateral_regions_match_a_greedy_capture_simulation() -> None:
    """Instant transfer: inside the region (by 1 %) the greedy stepper stops; outside (by
    1 %) it does not."""
    regions = capture_regions(LIM)
    for k, side in ((0, 1), (1, -1)):
        lo, hi = regions[1, k]
        assert _stop(0.99 * hi, side, 40) and _stop(0.99 * lo, side, 40)
        assert not _stop(1.01 * hi, side, 40) and not _stop(1.01 * lo, side, 40)
    # the swing foot's own side reaches farther than across the stance foot
    assert regions[1, 0, 1] > -regions[1, 0, 0]


def _xi_after(xi: float, p_old: float, p_new: float, T: float) -> float:
    """Capture point after a stance of ``T`` [s] by numerical integration of
    ``xi' = w (xi - p(t))``, the CoP ramping from ``p_old`` to ``p_new`` over the double
    support, then at ``p_new`` (independent of the module's closed forms)."""
    w, D = RAMP.w, RAMP.t_ds

    def p(t: float) -> float:
        return p_old + (p_new - p_old) * min(t / D, 1.0)

    sol = solve_ivp(lambda t, x: [w * (x[0] - p(t))], (0.0, T), [xi], rtol=1e-11,
                    atol=1e-12, max_step=D / 20)
    return float(sol.y[0, -1])


def test_the_load_transfer_costs_kappa_of_the_step() -> None:
    """Oracle: integrated through its double support, a stance that starts with the capture
    point ``b`` from the new foot and the old foot ``Delta`` behind ends where a stance with
    the load on the new foot from the start would end from ``b + kappa Delta``."""
    kappa = RAMP.kappa
    assert kappa == pytest.approx(transfer_loss(RAMP.w, RAMP.t_ds))
    assert 0.05 < kappa < 0.5 * RAMP.w * RAMP.t_ds + 1e-12  # ~ w D / 2 for a short ramp
    T = RAMP.t_ds + 0.3
    for b, delta in ((0.1, 0.6), (-0.05, 0.3), (0.2, -0.4)):
        ramped = _xi_after(b, -delta, 0.0, T)
        at_once = (b + kappa * delta) * math.exp(RAMP.w * T)
        assert ramped == pytest.approx(at_once, abs=1e-8)
    assert transfer_loss(RAMP.w, 0.0) == 0.0
    assert limits(GAIT, transfer=False).kappa == 0.0


def _stop_ramped(beta: float, side: int, steps: int) -> bool:
    """Independent lateral simulation with the load transfer, by numerical integration:
    the CoP at the box edge toward the capture point, the quickest stance, each new foot
    where the capture point is nearest to it at the end of the next double support (that
    end is affine in the foot: two integrations per CoP side give it), within the step
    range.  Starts at a landing with the old foot where the new one is (so ``beta = b``);
    stopped when the capture point is inside the box at the end of a double support."""
    lo, hi = RAMP.cop[1]
    D, T = RAMP.t_ds, RAMP.T_lo
    f, xi, p_old = 0.0, beta, None
    for _ in range(steps):
        p_new = f + (hi if xi - f > 0 else lo)
        xi_ds = _xi_after(xi, p_new if p_old is None else p_old, p_new, D)
        if lo <= xi_ds - f <= hi:
            return True
        end = _xi_after(xi_ds, p_new, p_new, T - D)
        d_lo, d_hi = (-RAMP.cross, RAMP.step_y) if side > 0 else (-RAMP.step_y, RAMP.cross)
        best = None
        for c in (lo, hi):
            g0 = _xi_after(end, p_new, f + c, D) - f
            g1 = _xi_after(end, p_new, f + 1.0 + c, D) - (f + 1.0) - g0
            step = min(max(-g0 / g1, d_lo), d_hi)  # the offset's root, within the range
            off = abs(g0 + g1 * step)
            if best is None or off < best[0]:
                best = (off, step)
        f, xi, p_old, side = f + best[1], end, p_new, -side
    return False


def test_ramped_lateral_regions_match_an_integrated_capture_simulation() -> None:
    """With the load transfer: inside the region (by 2 %) the integrated greedy stepper
    stops; outside (by 2 %) it does not; and the transfer shrinks every region."""
    regions, instant = capture_regions(RAMP), capture_regions(LIM)
    for k, side in ((0, 1), (1, -1)):
        lo, hi = regions[1, k]
        assert _stop_ramped(0.98 * hi, side, 30) and _stop_ramped(0.98 * lo, side, 30)
        assert not _stop_ramped(1.02 * hi, side, 30)
        assert not _stop_ramped(1.02 * lo, side, 30)
    assert np.all(np.abs(regions) < np.abs(instant))


def test_the_load_transfer_lowers_the_bound_in_single_support() -> None:
    """A push in single support: the transfer only costs (each later step is shorter)."""
    for direction in ((1.0, 0.0), (0.0, 1.0)):
        u = np.array(direction)
        assert largest_push(GAIT, u, 0.2, 0.6) < largest_push(GAIT, u, 0.2, 0.6,
                                                             transfer=False)


def test_the_undisturbed_gait_is_capturable_and_a_huge_push_is_not() -> None:
    Q = GAIT.state(0.0)
    state = np.array([Q[2:4] - Q[4:6], Q[8:10]])
    nothing = (np.zeros(2), 0.0, 0.1)
    assert capturable(LIM, state, 1, 0.0, 0.0, nothing)
    huge = (np.array([0.0, 3 * GAIT.model.weight]), 0.0, 0.3)
    assert not capturable(LIM, state, 1, 0.0, 0.0, huge)


@pytest.mark.parametrize("direction", [(1.0, 0.0), (0.0, -1.0)])
def test_bound_is_above_the_pushes_the_walker_catches(direction: tuple) -> None:
    """The walker catches 30 % of its weight for 0.2 s forward and toward the stance side a
    third into the stride (tests/threelp/test_recovery.py): the bound is above it."""
    bound = largest_push(GAIT, np.array(direction), 0.2, 0.3)
    assert bound > 0.3 * GAIT.model.weight * 0.2
    # and a longer push of the same force is harder: the impulse bound grows less than
    # the duration
    longer = largest_push(GAIT, np.array(direction), 0.5, 0.3)
    assert bound < longer < bound * 0.5 / 0.2


def test_bad_arguments_are_refused() -> None:
    with pytest.raises(ParameterError, match="direction"):
        largest_push(GAIT, np.array([0.0, 0.0]), 0.2, 0.0)
    with pytest.raises(ParameterError, match="duration"):
        largest_push(GAIT, np.array([1.0, 0.0]), -0.2, 0.0)
    with pytest.raises(ParameterError, match="gait"):
        limits("walk")  # type: ignore[arg-type]


def test_without_a_crossover_a_push_toward_the_stance_foot_is_caught_less() -> None:
    """Side-steps only (every step a foot width on its own side): the lateral regions
    shrink on the crossing side, and so does the bound of a push toward the stance foot;
    a push away from it loses little (its first step is a wide one, not a crossover)."""
    side = limits(GAIT, crossover=False)
    assert side.cross == pytest.approx(-0.4 * GAIT.model.body.foot_length)
    toward, away = np.array([0.0, -1.0]), np.array([0.0, 1.0])
    assert largest_push(GAIT, toward, 0.2, 0.0, lim=side) < \
        0.8 * largest_push(GAIT, toward, 0.2, 0.0)
    assert largest_push(GAIT, away, 0.2, 0.0, lim=side) > \
        0.8 * largest_push(GAIT, away, 0.2, 0.0)
    # the pushes the sagittal axis sees do not depend on crossing at all
    fwd = np.array([1.0, 0.0])
    assert largest_push(GAIT, fwd, 0.2, 0.3, lim=side) == largest_push(GAIT, fwd, 0.2, 0.3)
