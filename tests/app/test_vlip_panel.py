"""The VLIP/HZD panel on a real viser server (no browser): walker, controls, plots, maps."""

from __future__ import annotations

import statistics
import threading
import time
from collections.abc import Callable, Iterator

import numpy as np
import pytest

viser = pytest.importorskip("viser")
pytest.importorskip("matplotlib")

from app.panels.vlip import VlipPanel  # noqa: E402
from threelp.vlip import lambda_L, periodic_orbit, return_map_eigenvalues  # noqa: E402

FRAME = 1.0 / 60.0


@pytest.fixture
def panel(server: viser.ViserServer) -> Iterator[VlipPanel]:
    tab = server.gui.add_tab_group().add_tab("VLIP/HZD")
    p = VlipPanel(server, tab)
    yield p
    p.close()


def pump(p: VlipPanel, until: Callable[[], bool], timeout: float = 30.0) -> None:
    """Call ``update`` like a display loop (``dt`` = the wall time since the last call)
    until ``until()`` holds (or fail after ``timeout`` [s])."""
    t0 = last = time.monotonic()
    while not until():
        now = time.monotonic()
        if now - t0 > timeout:
            raise AssertionError("condition not reached in time")
        p.update(now - last)
        last = now
        time.sleep(0.002)


def frames(p: VlipPanel, n: int, dt: float = FRAME) -> None:
    for _ in range(n):
        p.update(dt)
        time.sleep(0.001)


def assert_shown_finite(p: VlipPanel) -> None:
    """Nothing the panel shows is NaN: scene nodes, plot data, texts."""
    for node in (p._com, p._swing_foot, p._stance_foot, p._root):
        assert np.isfinite(node.position).all()
    for lines in (p._legs, p._ellipse, p._trail):
        assert np.isfinite(lines.points).all()
    assert np.isfinite(p._footholds.points).all()
    for plot in (p.gui_per_step, p.gui_3lp_errors):
        assert all(np.isfinite(a).all() for a in plot.data)
    for md in (p.gui_info, p.gui_map_info, p.gui_3lp_info):
        assert "nan" not in md.content.lower()
    assert 0.0 <= p.gui_map_bar.value <= 100.0


def walker_ready(p: VlipPanel) -> bool:
    return p._chunk is not None and p._analysis is not None and p._analysis.orbit is not None


def test_panel_walks_the_periodic_orbit_at_display_rate(panel: VlipPanel):
    pump(panel, lambda: walker_ready(panel))
    o = panel._analysis.orbit
    assert (o.C, o.T, o.a, o.z0) == (1.1, 0.7, 0.02, 0.7)
    assert "asymptotically stable" in panel.gui_info.content
    xs, t_steps = [], []
    for _ in range(150):  # 2.5 s of walking: about 3.5 steps
        panel.update(FRAME)
        com, stance, swing = (np.asarray(n.position) for n in
                              (panel._com, panel._stance_foot, panel._swing_foot))
        # the point mass on its telescoping stance leg: height z0 - a S_a (eq. 46), so
        # between z0 and z0 + a R (small: the ellipse is the zero level)
        assert 0.69 < com[2] < 0.75
        assert swing[2] >= 0.0 and stance[2] == 0.0
        legs = np.asarray(panel._legs.points)
        assert np.allclose(legs[0, 1], com, atol=1e-5) and np.allclose(legs[1, 0], com,
                                                                        atol=1e-5)
        # the stance foot is beside the CoM by about D/2 (the CoM is at Y in (0, 1))
        assert 0.0 < abs(com[1] - stance[1]) < panel.read_params().D
        xs.append(com[0])  # in the walker frame /vlip (the treadmill moves the frame)
        t_steps.append(panel._step)
        time.sleep(0.001)
    assert np.all(np.diff(xs) > 0)  # walking forward (treadmill: the frame moves back)
    speed = (xs[-1] - xs[0]) / (149 * FRAME)
    assert speed == pytest.approx(panel.read_params().S / o.T, rel=0.1)
    # with "follow" the CoM stays over the anchor
    world_x = np.asarray(panel._root.position)[0] + np.asarray(panel._com.position)[0]
    assert world_x == pytest.approx(panel.anchor[0], abs=1e-5)
    assert len(set(t_steps)) >= 3
    assert_shown_finite(panel)


def test_update_is_cheap(panel: VlipPanel):
    pump(panel, lambda: walker_ready(panel) and not panel._pending_images)
    times = []
    for _ in range(200):
        t0 = time.perf_counter()
        panel.update(FRAME)
        times.append(time.perf_counter() - t0)
    assert statistics.median(times) < 5e-3


def test_controls_change_the_orbit_and_plots(panel: VlipPanel):
    pump(panel, lambda: walker_ready(panel) and not panel._pending_images)
    before = panel.gui_eig.image.copy()
    panel.gui_C.value = 1.3
    panel.gui_a.value = 0.0
    panel.gui_T.value = 0.6
    panel.gui_S.value = 0.4
    pump(panel, lambda: panel._analysis.params.C == 1.3 and panel._analysis.params.a == 0.0
         and panel._analysis.params.T == 0.6 and panel._analysis.params.S == 0.4
         and not panel._pending_images)
    an = panel._analysis
    assert an.orbit.method == "closed form"
    assert an.orbit.Xdot0 == pytest.approx(periodic_orbit(1.3, 0.6).Xdot0, abs=1e-12)
    # the eigenvalues shown are the 3D LIP's {1, lambda_L, 0}
    assert f"{abs(float(lambda_L(1.3, 0.6, 0.7))):.4f}" in panel.gui_info.content
    assert "1.0000" in panel.gui_info.content
    assert not np.array_equal(before, panel.gui_eig.image)
    # the walker takes the new orbit and step length at its next support change
    assert panel._next_chunk is not None or panel._chunk.sim.S == 0.4
    pump(panel, lambda: panel._chunk.sim.S == 0.4, timeout=5)
    assert panel._chunk.sim.orbit is an.orbit or panel._chunk.sim.orbit.C == 1.3
    frames(panel, 60)
    assert_shown_finite(panel)


@pytest.mark.slow
def test_corner_of_the_control_ranges_walks_without_nan(panel: VlipPanel):
    pump(panel, lambda: walker_ready(panel))
    panel.gui_T.value = 0.4
    panel.gui_z0.value = 1.2
    panel.gui_a.value = 0.05
    panel.gui_C.value = 2.5
    pump(panel, lambda: panel._analysis.params.C == 2.5 and panel._analysis.params.z0 == 1.2)
    o = panel._analysis.orbit
    assert o.check() < 1e-9 and o.D_X > 0  # the orbit exists there (found by shooting)
    # the panel's warm-started Newton finds the library's orbit
    ref = periodic_orbit(2.5, 0.4, 0.05, 1.2)
    assert abs(o.Xdot0 - ref.Xdot0) < 1e-9 and abs(o.D_Y - ref.D_Y) < 1e-9
    pump(panel, lambda: panel._chunk.sim.orbit.C == 2.5, timeout=10)
    frames(panel, 60)
    w = panel._chunk.sim.orbit
    assert (w.C, w.T, w.a, w.z0, w.Xdot0) == (o.C, o.T, o.a, o.z0, o.Xdot0)
    assert_shown_finite(panel)


def test_missing_orbit_is_reported_and_the_walker_keeps_walking(panel: VlipPanel):
    from app.panels.vlip import Params

    pump(panel, lambda: walker_ready(panel))
    chunk = panel._chunk
    # beyond the sliders (T = 0.1 s, a = 0.1 m): the CoM would start ahead of the foot
    panel._gen += 1
    panel._jobs.put(("params", panel._gen, (Params(C=1.1, a=0.1, T=0.1), None)))
    pump(panel, lambda: "no periodic orbit" in panel.gui_info.content)
    assert "support-foot shift" in panel.gui_info.content
    t0, x0 = panel._time, np.asarray(panel._com.position)[0]
    frames(panel, 30)
    assert panel._chunk.sim.orbit.C == chunk.sim.orbit.C == 1.1  # the old orbit walks on
    assert panel._time > t0 and np.asarray(panel._com.position)[0] > x0
    assert_shown_finite(panel)


def test_perturbation_decays_on_a_stable_vlip_orbit(panel: VlipPanel):
    pump(panel, lambda: walker_ready(panel) and not panel._pending_images)
    old, analysis = panel._chunk, panel._analysis
    t_push = panel._time
    panel.perturb((0.1, 0.05))
    pump(panel, lambda: panel._chunk is not old and panel._analysis is not analysis)
    ch, an = panel._chunk, panel._analysis
    # the push starts at a support change of the old chunk, at least SWITCH_MARGIN ahead
    ends = old.t0 + old.sim.start + old.sim.duration
    k = int(np.flatnonzero(np.isclose(ends, ch.t0))[0])
    assert ch.t0 >= t_push + 0.25 - 1e-9
    # ... with the velocity change added to the post-impact velocity of eq. (27)
    o = ch.sim.orbit
    assert ch.v0[0] == pytest.approx(old.sim.Xdot[k] + 0.1 - o.Xdot0, abs=1e-12)
    assert ch.v0[1] == pytest.approx(-old.sim.Ydot[k] + 0.05 - o.Ydot0, abs=1e-12)
    # the feet: the new stance foot is where the old swing foot landed (eq. 32), and the new
    # swing foot leaves the old stance foot (not the periodic (-1, 1): the steps differ)
    def world_foot(c, j):
        return c.base + np.array([c.sim.footholds[j, 0], c.flip * c.sim.footholds[j, 1]])

    assert np.allclose(ch.base, world_foot(old, k + 1), atol=1e-12)
    S, D = ch.sim.S, ch.sim.D
    for j, prev in ((0, world_foot(old, k)), (1, world_foot(ch, 0))):
        lift = ch.world(j, ch.swing[j].metric(o.X0, o.Y0, S, D))[0]
        assert np.allclose(lift[:2], prev, atol=1e-9) and abs(lift[2]) < 1e-9
    assert abs(np.linalg.norm(world_foot(ch, 1) - world_foot(ch, 0)) -
               np.hypot(S, D)) > 1e-3  # (a perturbed step)
    # the plots show PLOT_STEPS steps from the same start: the walker's first steps
    sim = an.sim
    assert sim.steps == 30 and sim.fell is None
    assert np.allclose(sim.X[: ch.sim.steps], ch.sim.X, atol=1e-12)
    e = np.linalg.norm(sim.error, axis=1)
    assert e[0] > 1e-2  # the pushed step is off the orbit ...
    delta = return_map_eigenvalues(o).spectral_radius
    assert delta < 1 and e[-1] < 0.2 * e[0]  # ... and the pendulum converges back (Fig. 9)
    pump(panel, lambda: len(panel.gui_per_step.data[0]) == sim.steps)
    assert np.allclose(panel.gui_per_step.data[1], sim.L)
    assert np.allclose(panel.gui_per_step.data[2], sim.kinetic_energy)
    frames(panel, 120)
    assert_shown_finite(panel)


def test_a_push_right_after_a_parameter_change_applies_both(panel: VlipPanel):
    pump(panel, lambda: walker_ready(panel))
    panel.gui_C.value = 1.3
    panel.update(FRAME)
    panel.perturb((0.1, 0.0))
    pump(panel, lambda: panel._chunk.sim.orbit.C == 1.3 and panel._chunk.v0[0] != 0.0
         and panel._analysis.orbit.C == 1.3)
    # the push acts on the new orbit (the walker was on it: its pre-impact Xdot is Xdot0)
    assert panel._chunk.v0[0] == pytest.approx(0.1, abs=1e-9)
    assert np.abs(panel._analysis.sim.error[0]).max() > 1e-2


@pytest.mark.slow
def test_walker_is_continuous_across_pushes_and_chunk_boundaries(panel: VlipPanel):
    """The walker's CoM never jumps: a push re-simulates the current step and changes the
    velocity at its end; a new chunk starts where the last one ended (30 steps each)."""
    panel.gui_follow.value = False  # the walker frame stays at the anchor
    pump(panel, lambda: walker_ready(panel))
    dt = 0.05
    chunks, coms, pushed = set(), [], False
    for i in range(700):  # 35 s: more than one chunk of 30 steps of 0.7 s
        panel.update(dt)
        chunks.add(id(panel._chunk))
        coms.append(np.asarray(panel._com.position, float).copy())
        if i == 100 and not pushed:
            panel.perturb((0.1, 0.05))
            pushed = True
        time.sleep(0.0125)  # 4 x real time
    assert len(chunks) >= 3  # the first, the pushed one, and an extension
    c = np.array(coms)
    jumps = np.linalg.norm(np.diff(c, axis=0), axis=1)
    # at most the distance the CoM covers in one frame at 1.5 times the walking speed
    assert jumps.max() < 1.5 * dt * panel.read_params().S / 0.7 * 1.5
    assert c[-1, 0] - c[0, 0] > 0.8 * 34 * panel.read_params().S / 0.7
    assert_shown_finite(panel)


def test_a_fall_is_shown_and_the_walker_restarts(panel: VlipPanel):
    panel.restart_delay = 0.2
    pump(panel, lambda: walker_ready(panel))
    chunk = panel._chunk
    panel.perturb((-3.0, 0.0))  # stops the forward motion: the pendulum falls back
    pump(panel, lambda: panel._chunk is not chunk)
    assert panel._chunk.sim.fell is not None
    pump(panel, lambda: "fell" in panel.gui_info.content, timeout=10)
    assert_shown_finite(panel)
    pump(panel, lambda: panel._chunk.sim.fell is None, timeout=10)
    frames(panel, 30)
    assert_shown_finite(panel)


def test_stability_map_runs_to_completion_in_the_background(panel: VlipPanel):
    pump(panel, lambda: walker_ready(panel))
    panel.gui_map_n.value = 5
    panel.gui_a.value = 0.02
    assert panel.start_stability_map()
    assert panel.gui_map_go.disabled and not panel.gui_map_cancel.disabled
    assert not panel.start_stability_map()  # one at a time
    pump(panel, lambda: not panel.map_running and panel.stability is not None, timeout=60)
    frames(panel, 10)
    m = panel.stability
    assert m.complete and m.delta.shape == (5, 5) and m.axis == "T"
    assert np.isfinite(m.delta[m.exists]).all() and m.exists.sum() >= 20
    assert panel.gui_map_bar.value == 100.0
    assert "done" in panel.gui_map_info.content
    assert not panel.gui_map_go.disabled and panel.gui_map_cancel.disabled
    assert "map" not in panel._pending_images  # the image was pushed to the GUI
    # the (C, a) map at fixed T: the LIP row a = 0 has delta = max(1, |lambda_L|)
    panel.gui_map_axis.value = "C x a (fixed T)"
    panel.gui_map_n.value = 4
    assert panel.start_stability_map()
    pump(panel, lambda: not panel.map_running and panel.stability.axis == "a", timeout=60)
    m = panel.stability
    ref = np.maximum(1.0, np.abs(lambda_L(m.C, m.T, m.z0)))
    assert np.abs(m.delta[0] - ref).max() < 1e-6
    assert_shown_finite(panel)


def test_stability_map_can_be_cancelled(panel: VlipPanel):
    pump(panel, lambda: walker_ready(panel))
    panel.gui_map_n.value = 40
    assert panel.start_stability_map()
    pump(panel, lambda: panel.gui_map_bar.value > 0.0, timeout=30)
    panel.cancel_stability_map()
    pump(panel, lambda: not panel.map_running, timeout=30)
    frames(panel, 5)
    m = panel.stability
    assert m is not None and not m.complete
    assert 0.0 < panel.gui_map_bar.value < 100.0
    assert "cancelled" in panel.gui_map_info.content
    # the walker kept walking while the map was computed
    k0 = panel._time
    frames(panel, 30)
    assert panel._time > k0
    assert_shown_finite(panel)


class _FakeController:
    def eigenvalues(self) -> np.ndarray:
        return np.array([0.5, -0.2 + 0.1j, -0.2 - 0.1j, 0.05, 0.0, 0.01])


class _FakeWalker:
    """What the panel reads of a ``threelp.Walker``: stride-start errors and the controller."""

    def __init__(self) -> None:
        self.controller = _FakeController()
        self.errors: list[np.ndarray] = []
        self.stride = 0

    def touch_down(self, E: np.ndarray) -> None:
        self.errors.append(E)
        self.stride += 1


def test_rate_scales_and_pauses_the_walker(panel: VlipPanel):
    pump(panel, lambda: walker_ready(panel))
    panel.rate = 0.0
    t0 = panel._time
    x0 = np.asarray(panel._com.position).copy()
    frames(panel, 20)
    assert panel._time == t0 and np.array_equal(np.asarray(panel._com.position), x0)
    panel.rate = 0.5
    frames(panel, 20)
    assert panel._time - t0 == pytest.approx(20 * FRAME * 0.5, rel=1e-9)


def test_3lp_poincare_view_follows_the_walker(panel: VlipPanel):
    w = _FakeWalker()
    panel.track_3lp(w)
    frames(panel, 3)
    panel.track_3lp(w)  # the same walker again (the app may call it every frame): no reset
    assert panel._seen_3lp[0] == id(w)
    E0 = np.array([0.02, -0.01, 0.01, 0.005, 0.1, -0.05])
    for k in range(6):
        w.touch_down(E0 * 0.5 ** k)
        frames(panel, 2)
    k, *E = panel.gui_3lp_errors.data
    assert np.array_equal(k, np.arange(1, 7))
    assert np.allclose(np.column_stack(E), [E0 * 0.5 ** i for i in range(6)])
    assert "spectral radius 0.500" in panel.gui_3lp_info.content
    pump(panel, lambda: "eig3lp" not in panel._pending_images)
    w.touch_down(np.full(6, np.nan))  # a broken stride is not drawn
    frames(panel, 2)
    assert_shown_finite(panel)
    panel.track_3lp(None)
    frames(panel, 2)


def test_close_stops_the_threads_and_removes_the_scene(server: viser.ViserServer):
    tab = server.gui.add_tab_group().add_tab("VLIP/HZD 2")
    p = VlipPanel(server, tab)
    pump(p, lambda: walker_ready(p))
    p.start_stability_map()
    threads = [p._worker, p._map_thread]
    p.close()
    assert not any(t.is_alive() for t in threads if t is not None)
    p.update(FRAME)  # harmless after close
    p.close()
    assert not any(t.name.startswith("vlip-") and t in threads
                   for t in threading.enumerate())


def test_3lp_poincare_view_of_a_real_walker_after_a_push(panel: VlipPanel):
    """Integration with ``threelp.Walker``: the stride-start errors after a push shrink
    (the closed-loop eigenvalues are inside the unit circle)."""
    from threelp.walker import GaitParameters, Walker

    w = Walker.from_parameters(GaitParameters())
    panel.track_3lp(w)
    for _ in range(60):
        w.advance(FRAME)
    w.push((40.0, 0.0), 0.2)
    for _ in range(600):  # 10 s
        w.advance(FRAME)
        assert w.fall is None
    frames(panel, 3)
    k, *E = panel.gui_3lp_errors.data
    E = np.column_stack(E)
    assert k[-1] == w.stride and E.shape[0] == min(len(w.errors), 40)
    rho = float(np.abs(w.controller.eigenvalues()).max())
    assert rho < 1 and f"spectral radius {rho:.3f}" in panel.gui_3lp_info.content
    n = np.linalg.norm(E, axis=1)
    assert n.max() > 1e-3 and n[-1] < 0.1 * n.max()
    assert_shown_finite(panel)


def test_heavy_jobs_run_in_a_child_process_that_close_ends(server: viser.ViserServer):
    import os

    p = VlipPanel(server, server.gui.add_tab_group().add_tab("VLIP child"))
    pump(p, lambda: walker_ready(p))
    proc = p._compute._proc
    assert p._compute.in_child and proc is not None and proc.pid != os.getpid()
    assert proc.poll() is None
    p.gui_map_n.value = 4
    assert p.start_stability_map()
    pump(p, lambda: not p.map_running and p.stability is not None, timeout=60)
    assert p._map_compute.in_child and p.stability.complete
    p.close()
    assert proc.poll() is not None and p._map_compute._proc.poll() is not None


def test_a_dead_child_falls_back_to_this_process(panel: VlipPanel):
    pump(panel, lambda: walker_ready(panel))
    panel._compute._proc.kill()
    panel._compute._proc.wait()
    panel.gui_C.value = 1.4
    pump(panel, lambda: panel._analysis.params.C == 1.4)
    assert not panel._compute.in_child
    assert panel._analysis.orbit.C == 1.4
    pump(panel, lambda: panel._chunk.sim.orbit.C == 1.4, timeout=10)
    assert_shown_finite(panel)


def test_without_a_child_process(server: viser.ViserServer, monkeypatch: pytest.MonkeyPatch):
    import app.panels.vlip as vlip_panel

    monkeypatch.setattr(vlip_panel, "USE_CHILD_PROCESS", False)
    p = VlipPanel(server, server.gui.add_tab_group().add_tab("VLIP no child"))
    try:
        pump(p, lambda: walker_ready(p))
        assert not p._compute.in_child and p._compute._proc is None
        p.perturb((0.05, 0.0))
        chunk = p._chunk
        pump(p, lambda: p._chunk is not chunk and p._chunk.v0[0] != 0.0)
        p.gui_map_n.value = 4
        assert p.start_stability_map()
        pump(p, lambda: not p.map_running and p.stability is not None, timeout=60)
        assert p.stability.complete and p._map_compute._proc is None
        assert_shown_finite(p)
    finally:
        p.close()
