"""The crowd: N walkers with varied bodies, speeds and headings, drawn as batched meshes.

``crowd_parameters(n, seed)`` draws the walkers (height 1.5-1.9 m, BMI 19-27, speed
0.7-1.3 m/s, step frequency on the height-scaled natural line, heading +-25 deg around
+x, on a jittered grid beside the main walker); infeasible draws fall back to the default
gait.  ``make_batch`` gives ``threelp.walker_batch.WalkerBatch`` (random phases) when it
exists, else a list of ``Walker`` behind the same interface (``advance``, ``snapshots``
in each walker's local frame, ``fallen``, ``reset``).  ``CrowdView`` draws every
walker's bones as instances of one capsule-like mesh (``add_batched_meshes_simple``, one
instance per bone, per-axis scales), positions wrapped into a ``WRAP`` m box around the
main walker so the crowd stays in view.  On a slope the crowd's node is tilted with the
ground (the crowd walks with flat-ground dynamics: a picture, not a simulation of it).
"""

from __future__ import annotations

import math

import numpy as np

from threelp.body import Body
from threelp.errors import GaitError, ParameterError
from threelp.walker import GaitParameters, Snapshot, Walker

__all__ = ["CrowdView", "crowd_parameters", "make_batch"]

WRAP = 16.0  # [m]
CROWD_BONES = (("hip_left", "knee_left"), ("knee_left", "ankle_left"),
               ("ankle_left", "toe_left"), ("hip_right", "knee_right"),
               ("knee_right", "ankle_right"), ("ankle_right", "toe_right"),
               ("hip_left", "hip_right"), ("pelvis", "neck"), ("neck", "head_top"))
RADII = (0.06, 0.045, 0.03, 0.06, 0.045, 0.03, 0.05, 0.12, 0.09)  # x height / 1.7


def crowd_parameters(n: int, seed: int = 0) -> tuple[list[GaitParameters], np.ndarray,
                                                     np.ndarray]:
    """``n`` varied parameter sets, origins (n, 2) [m] and headings (n,) [rad]."""
    rng = np.random.default_rng(seed)
    params, origins, headings = [], [], []
    cols = max(math.ceil(math.sqrt(n)), 1)
    for i in range(n):
        h = float(rng.uniform(1.5, 1.9))
        bmi = float(rng.uniform(19.0, 27.0))
        mass = bmi * h * h
        speed = float(rng.uniform(0.7, 1.3))
        freq = 1.8 * math.sqrt(1.7 / h) * float(rng.uniform(0.95, 1.1))
        p = GaitParameters(body=Body.human(mass, h), speed=speed, step_frequency=freq)
        try:
            p.gait()
        except (GaitError, ParameterError):
            p = GaitParameters()
        params.append(p)
        r, c = divmod(i, cols)
        origins.append((-1.5 * r + rng.uniform(-0.3, 0.3) - 1.0,
                        1.2 * (c - (cols - 1) / 2) + rng.uniform(-0.2, 0.2) + 1.5))
        headings.append(math.radians(float(rng.uniform(-25.0, 25.0))))
    return params, np.array(origins, dtype=float), np.array(headings, dtype=float)


class _ListBatch:
    """A list of ``Walker`` with the ``WalkerBatch`` interface (local frames)."""

    def __init__(self, params: list[GaitParameters], origins: np.ndarray,
                 headings: np.ndarray) -> None:
        self.params = params
        self.origins = np.asarray(origins, dtype=float)
        self.headings = np.asarray(headings, dtype=float)
        self.walkers = [Walker.from_parameters(p) for p in params]

    def advance(self, dt: float) -> None:
        for w in self.walkers:
            if not w.fallen:
                w.advance(dt)

    def snapshots(self) -> list[Snapshot]:
        return [w.snapshot() for w in self.walkers]

    @property
    def fallen(self) -> np.ndarray:
        return np.array([w.fallen for w in self.walkers], dtype=bool)

    def reset(self, i: int) -> None:
        self.walkers[i].reset()


def make_batch(params, origins, headings):
    """``WalkerBatch`` if the vectorized batch exists, else the list fallback."""
    try:
        from threelp.walker_batch import WalkerBatch
    except ImportError:
        return _ListBatch(params, origins, headings)
    phases = np.random.default_rng(len(params)).uniform(0.0, 1.0, len(params))
    try:
        return WalkerBatch(params, origins, headings, phases=phases)
    except TypeError:  # an older signature without phases
        return WalkerBatch(params, origins, headings)


def _dims(bodies: list[Body]) -> dict[str, np.ndarray]:
    names = ("h1", "pelvis_width", "thigh_length", "shank_length", "ankle_height",
             "foot_length", "heel_length", "trunk_length", "head_length")
    return {n: np.array([getattr(b, n) for b in bodies], dtype=float) for n in names}


def bones(snaps: list[Snapshot], dims: dict[str, np.ndarray],
          clearance: float = 0.05) -> np.ndarray:
    """Bone end points (N, len(CROWD_BONES), 2, 3) of N stick figures (world frame, z up),
    vectorized over the walkers (``app.skeleton.stick_pose`` for one)."""
    return bones_of(np.array([s.q for s in snaps]), np.array([s.d for s in snaps]),
                    np.array([s.stride_time for s in snaps]),
                    np.array([s.t_ds for s in snaps]), np.array([s.t_ss for s in snaps]),
                    np.array([s.slope for s in snaps]),
                    np.array([s.torso_angle for s in snaps]), dims, clearance)


def bones_of(q: np.ndarray, d: np.ndarray, t: np.ndarray, t_ds: np.ndarray,
             t_ss: np.ndarray, slope: np.ndarray, torso: np.ndarray,
             dims: dict[str, np.ndarray], clearance: float = 0.05) -> np.ndarray:
    """``bones`` from arrays: states ``q`` (N, 12), sides ``d``, stride times ``t``, timing
    ``t_ds``, ``t_ss`` [s], ``slope`` and ``torso`` angles [rad]."""
    n = q.shape[0]
    H = dims["h1"]
    z = np.zeros(n)
    pelvis = np.column_stack([q[:, 2], q[:, 3], H])
    stance = np.column_stack([q[:, 4], q[:, 5], z])
    r = np.clip((t - t_ds) / np.maximum(t_ss, 1e-9), 0.0, 1.0)
    lift = np.where(t > t_ds, np.sin(np.pi * r) * clearance * H, 0.0)
    swing = np.column_stack([q[:, 0], q[:, 1], lift])
    right = (d == 1)[:, None]
    feet = {"right": np.where(right, stance, swing), "left": np.where(right, swing, stance)}
    half = 0.5 * dims["pelvis_width"]
    l1, l2 = dims["thigh_length"], dims["shank_length"]
    j: dict[str, np.ndarray] = {"pelvis": pelvis}
    ex = np.array([1.0, 0.0, 0.0])
    for name, sign in (("left", 1.0), ("right", -1.0)):
        hip = pelvis + np.column_stack([z, sign * half, z])
        f = feet[name]
        ankle = f + np.column_stack([z, z, dims["ankle_height"]])
        v = ankle - hip
        norm = np.maximum(np.linalg.norm(v, axis=1), 1e-9)
        u = v / norm[:, None]
        L = np.clip(norm, 1e-6, l1 + l2 - 1e-9)
        a = (l1 * l1 - l2 * l2 + L * L) / (2 * L)
        hh = np.sqrt(np.maximum(l1 * l1 - a * a, 0.0))
        fwd = ex[None, :] - u[:, :1] * u
        fn = np.linalg.norm(fwd, axis=1)
        fwd = np.where((fn > 1e-9)[:, None], fwd / np.maximum(fn, 1e-9)[:, None], ex)
        j[f"hip_{name}"] = hip
        j[f"knee_{name}"] = hip + a[:, None] * u + hh[:, None] * fwd
        j[f"ankle_{name}"] = ankle
        j[f"toe_{name}"] = f + np.column_stack([dims["foot_length"] - dims["heel_length"], z,
                                                z])
    up_w = np.column_stack([np.sin(torso + slope), z, np.cos(torso + slope)])
    c, s_ = np.cos(slope), np.sin(slope)
    # up in the slope frame: R^T up_w with R = slope_to_world(slope)
    up = np.column_stack([c * up_w[:, 0] + s_ * up_w[:, 2], z, -s_ * up_w[:, 0] + c * up_w[:, 2]])
    j["neck"] = pelvis + dims["trunk_length"][:, None] * up
    j["head_top"] = j["neck"] + dims["head_length"][:, None] * up
    out = np.stack([np.stack([j[a_], j[b_]], axis=1) for a_, b_ in CROWD_BONES], axis=1)
    # slope frame -> world: x' = c x - s z, z' = s x + c z
    x, zz = out[..., 0].copy(), out[..., 2].copy()
    out[..., 0] = c[:, None, None] * x - s_[:, None, None] * zz
    out[..., 2] = s_[:, None, None] * x + c[:, None, None] * zz
    return out


def _z_to(d: np.ndarray) -> np.ndarray:
    """Quaternions (wxyz, (N, 4)) rotating +z onto the unit vectors ``d`` (N, 3)."""
    z = np.array([0.0, 0.0, 1.0])
    w = 1.0 + d @ z
    xyz = np.cross(np.broadcast_to(z, d.shape), d)
    q = np.column_stack([w, xyz])
    bad = w < 1e-9
    q[bad] = [0.0, 1.0, 0.0, 0.0]
    return q / np.linalg.norm(q, axis=1, keepdims=True)


def _capsule(segments: int = 10) -> tuple[np.ndarray, np.ndarray]:
    """A unit cylinder from z = 0 to 1 with radius 1 (closed ends)."""
    a = np.linspace(0, 2 * math.pi, segments, endpoint=False)
    ring = np.column_stack([np.cos(a), np.sin(a)])
    v = np.vstack([np.column_stack([ring, np.zeros(segments)]),
                   np.column_stack([ring, np.ones(segments)]), [[0, 0, 0], [0, 0, 1]]])
    f = []
    for i in range(segments):
        j = (i + 1) % segments
        f += [[i, j, segments + j], [i, segments + j, segments + i],
              [2 * segments, j, i], [2 * segments + 1, segments + i, segments + j]]
    return v.astype(np.float32), np.array(f, dtype=np.uint32)


class CrowdView:
    """The batched-mesh drawing of a crowd (``update`` with its snapshots)."""

    def __init__(self, server, n: int, seed: int = 0) -> None:
        self.server = server
        self.n = n
        params, origins, headings = crowd_parameters(n, seed)
        self.params = params
        self.origins, self.headings = origins, headings
        self.batch = make_batch(params, origins, headings)
        self.scales = np.array([p.body.height / 1.7 for p in params])
        self.dims = _dims([p.body for p in params])
        gaits = [p.gait() for p in params]
        self.t_ds = np.array([g.t_ds for g in gaits])
        self.t_ss = np.array([g.t_ss for g in gaits])
        self.slope = np.array([p.slope for p in params])
        self.torso = np.array([p.torso_angle for p in params])
        v, f = _capsule()
        k = n * len(CROWD_BONES)
        rng = np.random.default_rng(seed + 1)
        colors = np.repeat(rng.integers(70, 230, size=(n, 3)), len(CROWD_BONES), axis=0)
        self.handle = server.scene.add_batched_meshes_simple(
            "/world/crowd", v, f, batched_wxyzs=np.tile([1.0, 0, 0, 0], (k, 1)),
            batched_positions=np.zeros((k, 3)), batched_scales=np.ones((k, 3)),
            batched_colors=colors.astype(np.uint8), lod="off", cast_shadow=False)
        self._slope = 0.0

    def advance(self, dt: float) -> None:
        """All crowd walkers ``dt`` [s] further (fallen ones reset)."""
        self.batch.advance(dt)
        fallen = np.asarray(self.batch.fallen)
        if fallen.any() and hasattr(self.batch, "reset"):
            for i in np.flatnonzero(fallen):
                self.batch.reset(int(i))

    def draw(self, center: np.ndarray, slope: float = 0.0,
             offset: np.ndarray | None = None) -> None:
        """Update instance transforms.  ``center`` (2 or 3,) is the main walker's pelvis in
        its slope frame; the crowd (flat-ground walkers) is drawn in the same tilted plane
        (its node is turned by ``slope`` [rad] and moved by the snapshot's ``offset`` [m],
        like the ground: world = slope_to_world(slope) @ p + offset)."""
        if offset is not None:
            self.handle.position = np.asarray(offset, dtype=float)
        if slope != self._slope:
            self.handle.wxyz = np.array([math.cos(-slope / 2), 0.0, math.sin(-slope / 2), 0.0])
            self._slope = slope
        center = np.asarray(center, dtype=float)
        b = self.batch
        if all(hasattr(b, k) for k in ("q", "d", "t")):  # WalkerBatch: its arrays directly
            pos = bones_of(np.asarray(b.q), np.asarray(b.d), np.asarray(b.t), self.t_ds,
                           self.t_ss, self.slope, self.torso, self.dims)
        else:
            pos = bones(b.snapshots(), self.dims)
        if not hasattr(self.batch, "world_frame"):  # local frames: place and turn them
            c, sn = np.cos(self.headings), np.sin(self.headings)
            x, y = pos[..., 0].copy(), pos[..., 1].copy()
            pos[..., 0] = c[:, None, None] * x - sn[:, None, None] * y + self.origins[:, 0,
                                                                                    None, None]
            pos[..., 1] = sn[:, None, None] * x + c[:, None, None] * y + self.origins[:, 1,
                                                                                     None, None]
        # Wrap each walker (by its pelvis) into a box around the main walker.
        pelvis = pos[:, 7, 0, :]
        d = pelvis[:, :2] - center[:2]
        shift = -WRAP * np.round(d / WRAP)
        pos[..., 0] += shift[:, None, None, 0]
        pos[..., 1] += shift[:, None, None, 1]
        a = pos[:, :, 0, :].reshape(-1, 3)
        b = pos[:, :, 1, :].reshape(-1, 3)
        d = b - a
        length = np.linalg.norm(d, axis=1)
        u = d / np.maximum(length, 1e-9)[:, None]
        r = (np.array(RADII)[None, :] * self.scales[:, None]).reshape(-1)
        scales = np.column_stack([r, r, np.maximum(length, 1e-4)])
        self.handle.batched_positions = a.astype(np.float32)
        self.handle.batched_wxyzs = _z_to(u).astype(np.float32)
        self.handle.batched_scales = scales.astype(np.float32)

    def remove(self) -> None:
        self.handle.remove()
