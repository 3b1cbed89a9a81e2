"""The five gait scenarios of seed 000 ("Numerical examples"): periodic gaits of
``threelp.gait`` with inputs fixed or costed as the paper describes them."""

from __future__ import annotations

import numpy as np

from threelp.body import Body
from threelp.errors import GaitError, check_instance, check_range
from threelp.flow import stride_flow
from threelp.gait import _HIP, SPEED_RANGE, Y_D, Gait, limit_errors, solve_gait
from threelp.model import Model
from threelp.symmetry import relaxed_stride_time

__all__ = ["SCENARIOS", "lip_like_body", "scenario"]


SCENARIOS = ("pseudo_passive", "long_double_support", "stage_walking", "cop_modulation",
             "lip_like")


def lip_like_body(body: Body) -> Body:
    """Seed 000's LIP-like body: most of the leg mass moved to the torso, masses close to
    the pelvis (90 % of each leg's mass to the torso, ``h2`` and ``h3`` at 10 %) and a
    minimal pelvis width (10 %)."""
    return body.with_(m1=body.m1 + 2 * 0.9 * body.m2, m2=0.1 * body.m2, h2=0.1 * body.h2,
                      h3=0.1 * body.h3, pelvis_width=0.1 * body.pelvis_width,
                      leg_inertia=0.1 * body.leg_inertia)


def scenario(name: str, model: Model | None = None, *, speed: float = 1.0,
             t_ds: float = 0.1, check_limits: bool = False) -> Gait:
    """One of the five gait scenarios of seed 000 ("Numerical examples") at ``speed`` [m/s].

    The timing is the pseudo-passive one (``t_ds`` [s], ``t_ss`` from
    ``relaxed_stride_time``; 0.5782 s for Table 2's adult, not the paper's 0.6028):

    - ``pseudo_passive``: no hip or ankle torque at all (``U = V = 0``);
    - ``long_double_support``: the same stride time with ``t_ds`` doubled, ankle torques
      zero, least hip torques;
    - ``stage_walking``: ankle torques zero, least lateral pelvis velocity over the stride
      (sampled at 24 times): no lateral bounce;
    - ``cop_modulation``: ``U_a = 0``, ``V_a = [tau_CoP, 0]`` with ``tau_CoP`` moving the
      CoP over half a foot length under the full load, least hip torques;
    - ``lip_like``: the ``lip_like_body`` model, ankle torques zero, the step width of the
      pseudo-passive gait imposed.

    ``speed`` within ``SPEED_RANGE``; with ``check_limits`` a gait beyond the geometric
    limits (``limit_errors``) raises ``GaitError`` (off by default: seed 000's figures show
    the scenarios at speeds whose steps pass 1 h1).
    """
    model = Model(Body.ijrr_adult()) if model is None else model
    check_instance("model", model, Model)
    if not isinstance(name, str) or name not in SCENARIOS:
        raise GaitError(f"unknown scenario {name!r}; choose one of {', '.join(SCENARIOS)}",
                        "name", name)
    speed = check_range("speed", speed, *SPEED_RANGE, "m/s")
    t_ds = check_range("t_ds", t_ds, 0.0, 10.0, "s")
    check_instance("check_limits", check_limits, (bool, np.bool_))
    gait = _scenario(name, model, speed, t_ds)
    if check_limits:
        limit_errors(gait)
    return gait


def _scenario(name: str, model: Model, speed: float, t_ds: float) -> Gait:
    t_relax = relaxed_stride_time(model, t_ds)
    t_ss = t_relax - t_ds
    T = t_relax
    base = {4: 0.0, 5: 0.0, 20: 0.0, 21: 0.0, 22: 0.0, 23: 0.0, Y_D: 1.0, 0: -speed * T}
    zero_ankle = {14: 0.0, 15: 0.0, 18: 0.0, 19: 0.0}
    hip_cost = np.zeros((4, 25))
    hip_cost[np.arange(4), _HIP] = 1.0
    if name == "pseudo_passive":
        fixed = {**base, **{i: 0.0 for i in range(12, 20)}}
        return solve_gait(model, t_ds, t_ss, fixed, hip_cost, name, speed)
    if name == "long_double_support":
        return solve_gait(model, 2 * t_ds, T - 2 * t_ds, {**base, **zero_ankle}, hip_cost,
                          name, speed)
    if name == "stage_walking":
        flow = stride_flow(model, t_ds, t_ss)
        rows = []
        for t in np.linspace(0.0, T, 24):
            A, B, _ = flow.transition(float(t))
            rows.append(np.concatenate([A[9], B[9]]))  # lateral pelvis velocity
        cost = np.vstack([np.array(rows) * model.body.mass, 1e-6 * hip_cost])
        return solve_gait(model, t_ds, t_ss, {**base, **zero_ankle}, cost, name, speed)
    if name == "cop_modulation":
        tau = model.normal_load * 0.5 * model.body.foot_length
        fixed = {**base, 14: 0.0, 15: 0.0, 18: tau, 19: 0.0}
        return solve_gait(model, t_ds, t_ss, fixed, hip_cost, name, speed)
    # lip_like
    width = _scenario("pseudo_passive", model, speed, t_ds).step_width
    lip = model.with_(body=lip_like_body(model.body))
    return solve_gait(lip, t_ds, t_ss, {**base, **zero_ankle, 1: width}, hip_cost, name, speed)
