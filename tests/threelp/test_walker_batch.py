"""WalkerBatch: a vectorized crowd equals lone Walkers on their orbits."""

from __future__ import annotations

import math

import numpy as np
import pytest

from threelp.errors import ParameterError
from threelp.walker import GaitParameters, Walker
from threelp.walker_batch import WalkerBatch

PARAMS = [GaitParameters(), GaitParameters(speed=-0.8),
          GaitParameters(speed=1.3, step_frequency=2.0, ds_fraction=0.0),
          GaitParameters(slope=math.radians(10), torso_angle=math.radians(20)),
          GaitParameters()]


def test_batch_equals_lone_walkers_at_random_frames() -> None:
    batch = WalkerBatch(PARAMS)
    lone = [Walker.from_parameters(p) for p in PARAMS]
    rng = np.random.default_rng(0)
    for _ in range(300):
        dt = float(rng.uniform(0.001, 0.4))
        batch.advance(dt)
        for w in lone:
            w.advance(dt)
    for i, w in enumerate(lone):
        q = w.q.copy()
        q[0:6] -= np.tile(w.gait.Q0[4:6], 3)  # the batch puts the first stance foot at 0
        assert np.abs(q - batch.q[i]).max() < 1e-9
        assert (w.stride, w.d) == (batch.stride[i], batch.d[i])
        assert np.allclose(batch.pelvis[i], w.state.pelvis - w.state.stance_foot
                           + batch.stance_foot[i], atol=1e-9)


def test_headings_origins_and_phases() -> None:
    b = WalkerBatch(PARAMS[:2], origins=np.array([[0.0, 0.0], [5.0, 1.0]]),
                    headings=np.array([0.0, math.pi / 2]), phases=np.array([0.0, 0.5]))
    assert b.t[1] == pytest.approx(0.5 * PARAMS[1].gait().t_stride)
    p0 = b.pelvis.copy()
    b.advance(2.0)
    moved = b.pelvis - p0
    assert moved[0, 0] > 1.5 and abs(moved[0, 1]) < 0.2  # +x at 1 m/s
    assert moved[1, 1] < -1.2 and abs(moved[1, 0]) < 0.2  # heading +y, walking backward
    pos, wxyz = b.transforms()
    assert np.allclose(pos[1], [5.0, 1.0, 0.0])
    assert np.allclose(np.linalg.norm(wxyz, axis=1), 1.0)
    snaps = b.snapshots()
    assert len(snaps) == 2 and snaps[1].d == b.d[1]
    assert np.array_equal(snaps[0].q, b.q[0])


def test_bad_batches_are_refused() -> None:
    with pytest.raises(ParameterError, match="params"):
        WalkerBatch([])
    with pytest.raises(ParameterError, match="origins"):
        WalkerBatch(PARAMS[:2], origins=np.zeros((3, 2)))
    with pytest.raises(ParameterError, match="phases"):
        WalkerBatch(PARAMS[:1], phases=np.array([1.5]))


def test_reset_puts_a_walker_at_a_stride_start_where_it_stands() -> None:
    b = WalkerBatch(PARAMS[:2])
    b.advance(1.3)
    foot = b.stance_foot[1].copy()
    b.reset(1)
    assert b.t[1] == 0.0 and b.d[1] == 1
    assert np.allclose(b.stance_foot[1], foot)
    with pytest.raises(ParameterError, match="i"):
        b.reset(5)
