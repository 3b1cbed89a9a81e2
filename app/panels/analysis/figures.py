"""The Analysis tab's figures: seed 000's results for a walk's parameters (pure functions,
no GUI), and the compute jobs that make them (``app.compute``: run in the compute child).

- Gait scenarios (the five presets of ``threelp.scenario`` and the current walk): CoM
  sagittal vs lateral velocity (Fig. 8), feet and CoM over two strides (Fig. 9), one
  leg's hip / ankle torques and GRFs over a gait cycle (Fig. 10).
- Singular values of ``D_passive`` / ``D_active`` vs stride time, the relaxed stride time
  marked (Figs. 4-5).
- Efficiency contours over speed x step frequency (Fig. 12A at 10 / 20 / 30 % double
  support with the three peak lines, 12B with eq. (44)'s double support, 12C optimal),
  the human trend and the current walk's point; the optimal double-support share along
  the trend with its fitted line (Fig. 11).
- Every plot exports as PNG or CSV (``PlotData.to_png``, ``PlotData.csv``).

Jobs (``fn(emit, cancelled, ...)``, ``("progress", fraction)`` messages): ``scenarios``,
``singular_values``, ``efficiency``, ``fig11`` (each returns ``{name: PlotData | str}``
for the panel: plots by name, and a "status" text) and ``download`` (PNG or CSV bytes).
"""

from __future__ import annotations

import io
import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from app.settings import validate
from threelp import energetics as en
from threelp import frames, symmetry
from threelp.errors import ThreeLPError
from threelp.flow import stride_flow
from threelp.gait import Gait
from threelp.scenarios import SCENARIOS, scenario
from threelp.symmetry import T, relaxed_stride_time
from threelp.walker import GaitParameters
from threelp.wrenches import leg_cycle

__all__ = ["FIG9", "FIG10", "MAPS", "PlotData", "download", "efficiency", "efficiency_plot",
           "fig11", "fig11_plot", "scenario_plots", "scenarios", "singular_value_plot",
           "singular_values"]

COLORS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#111111")
FIG10 = {"GRF A/P [N]": ("grf", 0), "GRF M/L [N]": ("grf", 1), "GRF vertical [N]": ("grf", 2),
         "hip sagittal [N m]": ("hip", 0), "hip lateral [N m]": ("hip", 1),
         "hip transversal [N m]": ("hip", 2), "ankle sagittal [N m]": ("ankle", 0),
         "ankle lateral [N m]": ("ankle", 1), "ankle transversal [N m]": ("ankle", 2)}
FIG9 = {"sagittal position [m]": (0, "pos"), "lateral position [m]": (1, "pos"),
        "sagittal velocity [m/s]": (0, "vel"), "lateral velocity [m/s]": (1, "vel")}
MAPS = ("10 % double support", "20 % double support", "30 % double support",
        "eq. (44) double support", "optimal double support")


@dataclass
class PlotData:
    """One exportable plot: columns for CSV and either uPlot lines or a rendered image."""

    name: str
    columns: dict[str, np.ndarray]  # CSV columns (equal lengths, NaN-padded)
    title: str = ""
    x: str = ""  # column used as the x axis of line plots
    image: np.ndarray | None = None  # RGB (matplotlib figures)
    png: bytes | None = None

    def csv(self) -> bytes:
        names = list(self.columns)
        n = max(len(c) for c in self.columns.values())
        cols = [np.concatenate([np.asarray(c, float), np.full(n - len(c), np.nan)])
                for c in self.columns.values()]
        buf = io.StringIO()
        buf.write(",".join(names) + "\n")
        np.savetxt(buf, np.column_stack(cols), delimiter=",", fmt="%.9g")
        return buf.getvalue().encode()

    def to_png(self) -> bytes:
        if self.png is not None:
            return self.png
        fig = Figure(figsize=(6, 4), dpi=120)
        ax = fig.add_subplot()
        x = self.columns[self.x]
        for i, (k, y) in enumerate(c for c in self.columns.items() if c[0] != self.x):
            ax.plot(x, y, label=k, color=COLORS[i % len(COLORS)])
        ax.set_xlabel(self.x)
        ax.set_title(self.title)
        ax.legend(fontsize=7)
        ax.grid(alpha=0.3)
        return _png(fig)


def _png(fig: Figure) -> bytes:
    buf = io.BytesIO()
    FigureCanvasAgg(fig)
    fig.savefig(buf, format="png")
    return buf.getvalue()


def _rgb(fig: Figure) -> np.ndarray:
    canvas = FigureCanvasAgg(fig)
    canvas.draw()
    return np.asarray(canvas.buffer_rgba())[..., :3].copy()


# -- computations (pure functions of the parameters; the worker calls them) -----------
def _two_strides(gait: Gait, n: int = 120) -> dict[str, np.ndarray]:
    """Right foot, left foot and CoM (x, y) positions and velocities over two strides:
    the second stride starts from the exchanged state with mirrored inputs (as the
    walker does), both by the closed-form flow."""
    m = gait.model
    flow = stride_flow(m, gait.t_ds, gait.t_ss)
    ts = np.linspace(0.0, gait.t_stride, n)
    R2 = gait.R.copy()
    R2[[1, 3, 5, 7, 9, 11]] *= -1.0
    R2[12] = -gait.R[12]
    Q1 = np.array([flow.map(float(t)) for t in ts]) @ np.concatenate([gait.Q0, gait.R, [1]])
    q = T @ Q1[-1]
    q[6:8] = q[10:12] = 0.0
    Q2 = np.array([flow.map(float(t)) for t in ts]) @ np.concatenate([q, R2, [1]])
    right = np.vstack([Q1[:, [4, 5, 10, 11]], Q2[:, [0, 1, 6, 7]]])
    left = np.vstack([Q1[:, [0, 1, 6, 7]], Q2[:, [4, 5, 10, 11]]])
    Q = np.vstack([Q1, Q2])
    com = frames.com_of(m.body, Q, m.torso_angle + m.slope, m.pelvis_height)[:, :2]
    vcom = frames.com_velocity_of(m.body, Q)
    return {"t": np.concatenate([ts, ts + gait.t_stride]), "right": right, "left": left,
            "com": np.hstack([com, vcom])}


def _gaits(params: GaitParameters) -> dict[str, Gait]:
    """The five scenarios on the current body and world at the current speed, and the
    current walk itself; scenarios with no solution are left out."""
    model = params.model()
    out: dict[str, Gait] = {}
    for name in SCENARIOS:
        try:
            out[name] = scenario(name, model, speed=params.speed, t_ds=0.1)
        except (ThreeLPError, ValueError):
            continue
    try:
        out["current"] = params.gait()
    except (ThreeLPError, ValueError):
        pass
    return out


def scenario_plots(params: GaitParameters, fig10: str = "hip sagittal [N m]",
                   fig9: str = "sagittal velocity [m/s]", fig9_gait: str = "pseudo_passive",
                   progress: Callable[[float], None] | None = None) -> dict[str, PlotData]:
    """Figs. 8 (image), 9 and 10 (lines) for the scenarios of ``params``."""
    gaits = _gaits(params)
    kind, axis = FIG10[fig10]
    pct = np.linspace(0.0, 100.0, 201)
    cols10: dict[str, np.ndarray] = {"gait cycle [%]": pct}
    fig = Figure(figsize=(5.5, 4.2), dpi=110)
    ax = fig.add_subplot()
    cols8: dict[str, np.ndarray] = {}
    for i, (name, g) in enumerate(gaits.items()):
        c = leg_cycle(g, n=200)
        y = getattr(c, kind)[:, axis]
        cols10[name] = np.interp(pct, 100.0 * c.t / (2 * g.t_stride), y)
        two = _two_strides(g)
        vx, vy = two["com"][:, 2], two["com"][:, 3]
        ax.plot(vy, vx, color=COLORS[i % len(COLORS)], label=name)
        cols8[f"{name} lateral [m/s]"], cols8[f"{name} sagittal [m/s]"] = vy, vx
        if progress is not None:
            progress((i + 1) / (len(gaits) + 1))
    ax.set_xlabel("CoM lateral velocity [m/s]")
    ax.set_ylabel("CoM sagittal velocity [m/s]")
    ax.set_title("Fig. 8: CoM velocities over two strides")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    g9 = gaits.get(fig9_gait) or next(iter(gaits.values()))
    two = _two_strides(g9)
    axis9, what = FIG9[fig9]
    off = 0 if what == "pos" else 2
    cols9 = {"t [s]": two["t"], "right foot": two["right"][:, axis9 + off],
             "left foot": two["left"][:, axis9 + off], "CoM": two["com"][:, axis9 + off]}
    out = {"fig8": PlotData("fig8", cols8, "Fig. 8", image=_rgb(fig), png=_png(fig)),
           "fig9": PlotData("fig9", cols9, f"Fig. 9: {g9.name}", "t [s]"),
           "fig10": PlotData("fig10", cols10, f"Fig. 10: {fig10}", "gait cycle [%]")}
    if progress is not None:
        progress(1.0)
    return out


def singular_value_plot(params: GaitParameters, kind: str = "passive", n: int = 160
                        ) -> tuple[PlotData, float]:
    """Singular values of ``D_kind`` vs stride time at the walk's double support (0.3 s if
    none), with the relaxed stride time; returns ``(plot, t_relax)``."""
    model = params.model()
    t_ds = params.ds_fraction / params.step_frequency or 0.3
    t_relax = relaxed_stride_time(model, t_ds)
    eps = 1e-6 * t_relax
    ts = np.union1d(np.linspace(t_ds + 0.02, 2.0 * t_relax, n),
                    [t_relax - eps, t_relax, t_relax + eps])
    sv = symmetry.singular_values(model, t_ds, ts, kind=kind)
    floor = 1e-12 * float(np.max(np.abs(sv)))
    cols: dict[str, np.ndarray] = {"t_stride [s]": ts}
    for i in range(sv.shape[1]):
        cols[f"sigma {i + 1}"] = np.maximum(np.abs(sv[:, i]), floor)
    marker = np.full(len(ts), floor)  # a vertical line at t_relax on the log axis
    marker[np.argmin(np.abs(ts - t_relax))] = float(np.max(np.abs(sv)))
    cols["t_relax"] = marker
    title = f"D_{kind}, t_relax = {t_relax:.4f} s"
    return PlotData("singular_values", cols, title, "t_stride [s]"), t_relax


def efficiency_plot(params: GaitParameters, which: str = MAPS[0], size: int = 30,
                    progress: Callable[[float], None] | None = None) -> PlotData:
    """Efficiency contours over speed x step frequency for the current body and world,
    the 10 / 20 / 30 % peak lines, the human trend and the current walk (Fig. 12)."""
    model = params.model()
    speeds = np.linspace(0.5, 2.2, size)
    freqs = np.linspace(1.0, 3.0, size) * math.sqrt(1.7 / model.body.height)
    parts = 4 if which in MAPS[:3] else 5
    done = [0]

    def sub(f: float) -> None:
        if progress is not None:
            progress(min((done[0] + f) / parts, 0.999))

    lines = {}
    for k, share in enumerate((0.1, 0.2, 0.3)):
        lines[share] = en.efficiency_grid(model, speeds, freqs, share, progress=sub)
        done[0] = k + 1
    if which == MAPS[3]:
        grid = en.efficiency_grid(model, speeds, freqs,
                                  lambda v, f: float(np.clip(np.polyval(en.PAPER_DS_LINE, v),
                                                             0.0, 0.6)), progress=sub)
    elif which == MAPS[4]:
        small = max(6, size // 3)
        grid = en.optimal_ds_grid(model, np.linspace(0.5, 2.2, small),
                                  np.linspace(freqs[0], freqs[-1], small), progress=sub)
    else:
        grid = lines[float(which.split()[0]) / 100.0]
    fig = Figure(figsize=(6, 4.6), dpi=110)
    ax = fig.add_subplot()
    E = np.ma.masked_invalid(grid.efficiency)
    cs = ax.contourf(grid.speeds, grid.frequencies, E, levels=14, cmap="viridis")
    fig.colorbar(cs, ax=ax, label="efficiency 1/CoT [kg m/J]")
    ax.contour(grid.speeds, grid.frequencies, grid.valid.astype(float), levels=[0.5],
               colors="w", linestyles=":", linewidths=1)
    cols: dict[str, np.ndarray] = {"speed [m/s]": speeds}
    for share, g in lines.items():
        _, peak, inside = g.peak_line()
        ax.plot(speeds[inside], peak[inside], "--", lw=1.5, label=f"peak, {share:.0%} DS")
        cols[f"peak frequency {share:.0%} DS [steps/s]"] = np.where(inside, peak, np.nan)
    human = en.human_step_frequency(speeds, model.body.height)
    ax.plot(speeds, human, "k-", lw=2, label="human trend (stand-in)")
    cols["human trend [steps/s]"] = human
    ax.plot([params.speed], [params.step_frequency], "r*", ms=14, label="current walk")
    ax.set_xlim(speeds[0], speeds[-1])
    ax.set_ylim(freqs[0], freqs[-1])
    ax.set_xlabel("speed [m/s]")
    ax.set_ylabel("step frequency [steps/s]")
    ax.set_title(f"Fig. 12: efficiency, {which}", fontsize=10)
    ax.legend(fontsize=7, loc="upper left")
    cols["grid speeds [m/s]"] = grid.speeds
    cols["grid frequencies [steps/s]"] = grid.frequencies
    for i, f in enumerate(grid.frequencies):
        cols[f"efficiency at {f:.3f} steps/s"] = grid.efficiency[i]
    if progress is not None:
        progress(1.0)
    return PlotData("efficiency", cols, ax.get_title(), image=_rgb(fig), png=_png(fig))


def fig11_plot(params: GaitParameters, progress: Callable[[float], None] | None = None
               ) -> tuple[PlotData, tuple[float, float]]:
    """Optimal double-support share along the human trend, its fit, the paper's and the
    human lines (Fig. 11), for the current body and world."""
    opt = en.optimal_ds_on_trend(params.model(), progress=progress)
    v = opt.speeds
    cols = {"speed [m/s]": v, "3LP optimum": opt.ds, "3LP fit": opt.line(v),
            "paper eq. (44)": np.polyval(en.PAPER_DS_LINE, v),
            "human eq. (43)": np.polyval(en.HUMAN_DS_LINE, v)}
    a, b = opt.fit
    title = f"Fig. 11: {a:+.3f} v + {b:.3f}"
    return PlotData("fig11", cols, title, "speed [m/s]"), opt.fit


# -- compute jobs ----------------------------------------------------------------------
Emit = Callable[[str, Any], None]


def _progress(emit: Emit, cancelled: Callable[[], bool]) -> Callable[[float], None]:
    from app.compute import progress

    return progress(emit, cancelled)  # a cancelled job stops at its next progress report


def scenarios(emit: Emit, cancelled: Callable[[], bool], params: GaitParameters,
              fig10: str, fig9: str, fig9_gait: str) -> dict[str, Any]:
    return scenario_plots(params, fig10, fig9, fig9_gait, _progress(emit, cancelled))


def singular_values(emit: Emit, cancelled: Callable[[], bool], params: GaitParameters,
                    kind: str) -> dict[str, Any]:
    plot, t_relax = singular_value_plot(params, kind)
    return {"singular_values": plot, "status": f"relaxed stride time {t_relax:.4f} s"}


def efficiency(emit: Emit, cancelled: Callable[[], bool], params: GaitParameters,
               which: str, size: int) -> dict[str, Any]:
    size = int(validate("analysis_grid", size))  # its cost grows with the square
    return {"efficiency": efficiency_plot(params, which, size, _progress(emit, cancelled))}


def fig11(emit: Emit, cancelled: Callable[[], bool], params: GaitParameters
          ) -> dict[str, Any]:
    plot, (a, b) = fig11_plot(params, _progress(emit, cancelled))
    return {"fig11": plot, "status": f"Fig. 11 fit: t_ds/t_stride = {a:+.3f} v + {b:.3f} "
            "(paper -0.11 v + 0.36, human -0.09 v + 0.345)"}


def download(emit: Emit, cancelled: Callable[[], bool], plot: PlotData, fmt: str) -> bytes:
    """The plot as a PNG image or a CSV table."""
    return plot.to_png() if fmt == "png" else plot.csv()
