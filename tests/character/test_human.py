"""Human-likeness of the converted gait (issue 4 acceptance; seed 001 section 5).

70 kg, 1.7 m, 1.3 m/s, 1.8 steps/s, double support from seed 000 eq. (43).  The curves
are also drawn to a PNG (``$WALK3LP_ARTIFACTS`` or pytest's tmp dir) to look at.
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np
import pytest

from tests.character.helpers import HUMAN, human_walker, stride_poses
from threelp.walker import GaitParameters, Walker


@pytest.fixture(scope="module")
def gait():
    w = human_walker(HUMAN)
    g = w.gait
    frames = stride_poses(w, 2 * g.t_stride, fps=480)
    t = np.array([s.time for s, _ in frames])
    tau = np.array([s.stride_time for s, _ in frames])
    d = np.array([s.d for s, _ in frames])
    z = np.array([p.pelvis_height for _, p in frames])
    ang = {k: np.array([p.joint_angles[k] for _, p in frames]) for k in frames[0][1].joint_angles}
    return g, frames, t, tau, d, z, ang


def test_pelvis_excursion_with_minima_in_double_support(gait):
    g, _, t, tau, _, z, _ = gait
    first = t < g.t_stride - 1e-9
    assert 0.02 <= z[first].max() - z[first].min() <= 0.06
    assert tau[first][np.argmin(z[first])] < g.t_ds + 1e-9


def test_knee_curve(gait):
    """Right leg: stance in stride 0 (d = +1), swing in stride 1."""
    g, _, _t, tau, d, _, ang = gait
    k = ang["knee_flexion_right"]
    stance, swing = d == 1, d == -1
    assert 2.0 <= k[0] <= 15.0  # heel strike
    early = stance & (tau < g.t_ds + 0.4 * g.t_ss)
    peak = k[early].max()  # loading response: a stance flexion peak
    assert 10.0 <= peak <= 25.0
    assert peak > k[0] + 5.0 and peak > k[stance & (np.abs(tau - g.t_ds - 0.5 * g.t_ss)
                                                   < 0.02)].min() + 5.0
    assert 45.0 <= k[swing].max() <= 70.0  # swing peak
    assert k.min() >= -1e-6


def test_hip_range(gait):
    _, _, _, _, _, _, ang = gait
    h = ang["hip_flexion_right"]
    assert 35.0 <= h.max() - h.min() <= 50.0
    assert -25.0 <= h.min() and h.max() <= 35.0


def test_ankle_plantarflexion_at_toe_off(gait):
    g, _, t, _tau, _d, _, ang = gait
    a = ang["ankle_dorsiflexion_right"]
    i = np.argmin(np.abs(t - (g.t_stride + g.t_ds)))  # right toe off (trailing in stride 1)
    assert a[i] < -10.0
    assert a.min() >= -36.0 and a.max() <= 25.0


def test_default_walk_is_in_clinical_ranges():
    """Default human at 1 m/s: hip about -10..+30, knee 0..65, ankle about -20..+15."""
    w = Walker.from_parameters(GaitParameters())
    frames = stride_poses(w, 2 * w.gait.t_stride, fps=240)
    for side in ("left", "right"):
        h = [p.joint_angles["hip_flexion_" + side] for _, p in frames]
        k = [p.joint_angles["knee_flexion_" + side] for _, p in frames]
        a = [p.joint_angles["ankle_dorsiflexion_" + side] for _, p in frames]
        assert -20.0 <= min(h) and max(h) <= 32.0
        assert -1e-6 <= min(k) and max(k) <= 70.0
        assert -25.0 <= min(a) and max(a) <= 20.0


def test_plot_artifact(gait, tmp_path_factory):
    mpl = pytest.importorskip("matplotlib")
    mpl.use("Agg")
    import matplotlib.pyplot as plt

    g, frames, t, _tau, _d, z, ang = gait
    out = Path(os.environ.get("WALK3LP_ARTIFACTS") or tmp_path_factory.mktemp("character"))
    out.mkdir(parents=True, exist_ok=True)
    fig, axes = plt.subplots(5, 1, figsize=(9, 14))
    axes[0].plot(t, z * 100)
    axes[0].set_ylabel("pelvis height [cm]")
    names = ("hip_flexion", "knee_flexion", "ankle_dorsiflexion")
    for ax, name in zip(axes[1:4], names, strict=True):
        for side in ("right", "left"):
            ax.plot(t, ang[f"{name}_{side}"], label=side)
        ax.set_ylabel(name + " [deg]")
        ax.grid(True)
        for k in range(3):
            ax.axvspan(k * g.t_stride, k * g.t_stride + g.t_ds, color="0.9")
    axes[1].legend()
    for _, p in frames[::24]:
        J = p.joints
        for side, c in (("left", "tab:orange"), ("right", "tab:blue")):
            pts = np.array([J[f"{k}_{side}"] for k in ("hip", "knee", "ankle", "heel", "toe",
                                                         "ankle")])
            axes[4].plot(pts[:, 0], pts[:, 2], c, lw=0.7)
        axes[4].plot([J["pelvis"][0], J["head_top"][0]], [J["pelvis"][2], J["head_top"][2]],
                     "k", lw=0.7)
    axes[4].set_aspect("equal")
    axes[4].set_xlabel("x [m] (shaded: double support)")
    fig.suptitle("70 kg, 1.7 m, 1.3 m/s, 1.8 steps/s")
    path = out / "character_gait.png"
    fig.savefig(path, dpi=80)
    plt.close(fig)
    assert path.stat().st_size > 10_000
