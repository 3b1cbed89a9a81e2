"""The crowd: varied feasible walkers, vectorized stick figures equal to the scalar ones."""

from __future__ import annotations

import numpy as np
import pytest

from app.crowd import CROWD_BONES, _dims, bones, crowd_parameters, make_batch
from app.skeleton import stick_pose


def test_parameters_are_varied_and_feasible():
    params, origins, headings = crowd_parameters(30, seed=3)
    assert len(params) == 30 and origins.shape == (30, 2) and headings.shape == (30,)
    heights = {round(p.body.height, 3) for p in params}
    speeds = {round(p.speed, 3) for p in params}
    assert len(heights) > 20 and len(speeds) > 20
    assert np.all(np.abs(headings) <= np.radians(25) + 1e-12)
    for p in params:
        p.gait()  # raises if infeasible


def test_vectorized_bones_match_the_stick_pose():
    params, origins, headings = crowd_parameters(12, seed=1)
    batch = make_batch(params, origins, headings)
    for _ in range(40):
        batch.advance(1 / 60)
    snaps = batch.snapshots()
    got = bones(snaps, _dims([p.body for p in params]))
    ref = np.array([[[stick_pose(s).joints[a], stick_pose(s).joints[b]] for a, b in CROWD_BONES]
                    for s in snaps])
    assert got.shape == (12, len(CROWD_BONES), 2, 3)
    np.testing.assert_allclose(got, ref, atol=1e-12)


def test_batch_keeps_walking_and_resets_falls():
    params, origins, headings = crowd_parameters(5, seed=2)
    batch = make_batch(params, origins, headings)
    for _ in range(120):
        batch.advance(1 / 30)
    assert not np.any(batch.fallen)
    x = [s.q[2] for s in batch.snapshots()]
    assert min(x) > 2.0  # four seconds at 0.7 .. 1.3 m/s


def test_vectorized_bones_on_a_slope_with_a_lean():
    from dataclasses import replace

    params, origins, headings = crowd_parameters(4, seed=5)
    params = [replace(p, slope=0.12, torso_angle=0.2) for p in params]
    batch = make_batch(params, origins, headings)
    for _ in range(25):
        batch.advance(1 / 60)
    snaps = batch.snapshots()
    got = bones(snaps, _dims([p.body for p in params]))
    ref = np.array([[[stick_pose(s).joints[a], stick_pose(s).joints[b]] for a, b in CROWD_BONES]
                    for s in snaps])
    np.testing.assert_allclose(got, ref, atol=1e-12)


def test_crowd_view_with_the_batch_matches_the_snapshots():
    """The fast path (the batch's arrays) draws what its snapshots say."""
    import viser

    from app.crowd import CrowdView
    from tests.app.helpers import free_port

    server = viser.ViserServer(port=free_port(), verbose=False)
    try:
        view = CrowdView(server, 6, seed=4)
        for _ in range(20):
            view.advance(1 / 30)
        b = view.batch
        ref = bones(b.snapshots(), view.dims)
        fast = None
        if all(hasattr(b, k) for k in ("q", "d", "t")):
            from app.crowd import bones_of

            fast = bones_of(np.asarray(b.q), np.asarray(b.d), np.asarray(b.t), view.t_ds,
                            view.t_ss, view.slope, view.torso, view.dims)
            np.testing.assert_allclose(fast, ref, atol=1e-12)
        view.draw(np.zeros(2), 0.1)
        assert view.handle.wxyz[2] == pytest.approx(np.sin(-0.05))  # tilted like the ground
        pos = np.asarray(view.handle.batched_positions)
        assert pos.shape == (6 * len(CROWD_BONES), 3) and np.all(np.isfinite(pos))
        view.remove()
    finally:
        server.stop()
