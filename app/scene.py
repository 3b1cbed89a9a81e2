"""The 3D scene: ground tilted with the slope, the skeleton, the 3LP overlay, push arrow,
footprints.  Meshes are built once (again only when the body changes); every frame only
node transforms and small point arrays are updated, inside ``server.atomic()``.

Every world point comes from ``threelp.frames`` (the snapshot's world geometry) or from
``character.pose``; nothing here re-derives a pelvis height or a torso direction.

Scene tree (all under ``/world``, which the follow camera (``app.follow``) translates by
``Scene.offset`` so the walker stays near the origin, and with ``View.turn`` turns so the
walker keeps facing the same way on screen):

- ``/world/ground``: a grid in the slope plane, re-centred under the walker in 1 m steps;
- ``/world/walker/body``: the skinned body (``app.skinned_view``: one bone per segment,
  skinned on the GPU) and ``/world/overlay/skeleton`` its stick figure, shown with the 3LP
  overlay; or, with ``skinned=False`` (or if the skinned body cannot be built),
  ``/world/walker/pelvis/.../<segment>``: one rigid mesh per segment of
  ``character.segment_meshes(body)`` (whatever segments the character has), nested as the
  glTF hierarchy nests them (``character.gltf.PARENTS``; a segment without a parent there
  hangs from ``/world/walker``).  ``Pose.segments`` are world poses; each rigid node gets
  its pose relative to its parent, so a rigid link's translation never changes and a
  frame sends one rotation per moving segment plus the pelvis's position;
- ``/world/overlay``: the three pendulums (stance leg, swing leg, torso: the 3LP pelvis,
  feet and torso CoM), CoP points and ground-reaction arrows
  (``threelp.wrenches.snapshot_wrenches``, 1 m per body weight, from each foot's CoP; if
  unavailable an estimate from the CoP toward the CoM);
- ``/world/push``: an arrow to the torso's push point while a push acts (0.5 m per 10 %
  of weight);
- ``/world/footprints``: the last ``FOOTPRINTS`` footprints (``app.footprints``: where
  and along which yaw each foot landed);
- ``/world/planned``: the next landings the walker plans (``app.planned_steps``), shown
  with the footprints.

``View`` holds what the person chose to see (follow camera, overlay, footprints); the
display loop passes it to ``update`` with each frame.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass

import numpy as np
import viser

import character
from app.follow import FollowCamera, ground_pose
from app.footprints import Footprints, draw_plates
from app.planned_steps import PlanMarks
from app.scene_lines import PointLines, RodArrows
from app.skinned_view import SkinnedSwap, SkinnedView
from character.gltf import PARENTS
from threelp import frames
from threelp.body import Body
from threelp.rotation import qconj, qmul, qrot
from threelp.walker import Snapshot

__all__ = ["FOOTPRINTS", "Scene", "View"]

FOOTPRINTS = 24
OVERLAY_RATE = 30.0  # [Hz] of the skeleton, CoPs and ground reactions
PENDULUM_COLOR = (220, 30, 30)
COP_COLOR = (250, 0, 150)
GRF_COLOR = (0, 160, 80)
DEFAULT_GRAVITY = 9.81  # [m/s^2] when a snapshot carries no model


@dataclass(frozen=True)
class View:
    """What the scene shows besides the skeleton."""

    follow: bool = True  # the camera follows the walker
    overlay: bool = True  # the 3LP pendulums, CoPs and ground reactions
    footprints: bool = True
    turn: bool = True  # the follow camera turns with the walker's heading


def _gravity(s: Snapshot) -> float:
    """The gravity [m/s^2] in effect for ``s``: arrows are drawn per body weight under it."""
    return DEFAULT_GRAVITY if s.model is None else float(s.model.gravity)


def _push_height(s: Snapshot) -> float:
    """Where torso forces act, up the torso from the pelvis [m] (``Model.push_height``)."""
    h = None if s.model is None else s.model.push_height
    return s.body.h3 if h is None else float(h)


def _box(lx: float, ly: float, lz: float) -> tuple[np.ndarray, np.ndarray]:
    v = np.array([[x, y, z] for x in (-lx / 2, lx / 2) for y in (-ly / 2, ly / 2)
                  for z in (0.0, lz)], dtype=np.float32)
    f = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                  [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]],
                 dtype=np.uint32)
    return v, f


class _Changed:
    """Assign node properties only when they change (every assignment is a message)."""

    def __init__(self) -> None:
        self._last: dict[tuple[int, str], object] = {}

    def set(self, handle, name: str, value) -> None:
        key = value if isinstance(value, bool) else tuple(np.round(np.ravel(value), 6))
        if self._last.get((id(handle), name)) != key:
            self._last[(id(handle), name)] = key
            setattr(handle, name, value)


class Scene:
    """Scene nodes of one walker; ``update(frame, view)`` once per display frame."""

    def __init__(self, server: viser.ViserServer, body: Body, *, skinned: bool = True) -> None:
        self.server = server
        self.use_skin = skinned
        self._swap: SkinnedSwap | None = None
        self.scene = server.scene
        self.view = View()
        self.offset = np.zeros(3)  # [m] translation of /world (the follow camera)
        self.last_pose: character.Pose | None = None
        self.body: Body | None = None
        self._body_time = 0.0
        self._segments: dict[str, object] = {}
        self._footprints = Footprints(FOOTPRINTS)
        self._prints_slope: float | None = None  # [rad] the ground the prints lie on
        self.camera = FollowCamera()
        self._overlay_time = -math.inf
        self._changed = _Changed()
        self.errors: list[str] = []
        self.root = self.scene.add_frame("/world", show_axes=False)
        self.ground = self.scene.add_grid(
            "/world/ground", width=20.0, height=20.0, plane="xy", cell_size=0.25,
            section_size=1.0, plane_color=(235, 235, 230), plane_opacity=0.6,
            shadow_opacity=0.2)
        self.walker = self.scene.add_frame("/world/walker", show_axes=False)
        self._build_body(body)
        # stance foot, swing foot, pelvis, torso CoM: the three pendulums
        self.legs = PointLines(self.scene, "/world/overlay/pendulums", 4,
                               [(0, 2), (1, 2), (2, 3)], PENDULUM_COLOR)
        self.cop = PointLines(self.scene, "/world/overlay/cop", 2, [], COP_COLOR, radius=0.02)
        # stance CoP, its force's tip, swing CoP, its tip
        self.grf = PointLines(self.scene, "/world/overlay/grf", 4, [(0, 1), (2, 3)],
                              GRF_COLOR, radius=0.008)
        self.push_arrow = RodArrows(self.scene, "/world/push", 1, (255, 40, 40))
        self.push_arrow.visible = False
        self._print_mesh = _box(0.22, 0.09, 0.005)
        self.prints = None
        self.planned = PlanMarks(self.scene, self._print_mesh)
        self.ground.wxyz = frames.slope_quaternion(0.0)

    # -- body --------------------------------------------------------------------------
    def _build_body(self, body: Body) -> None:
        for h in reversed(list(self._segments.values())):
            h.remove()
        self._segments = {}
        if self._swap is not None:
            self._swap.remove()
            self._swap = None
        if self.use_skin:
            try:
                self._swap = SkinnedSwap(self.scene, body)
            except Exception as err:  # the rigid segments instead (said in the log)
                self.errors.append(f"skinned body: {type(err).__name__}: {err}")
        meshes = {} if self.skinned is not None else character.segment_meshes(body)
        parent = {k: PARENTS.get(k) if PARENTS.get(k) in meshes else None for k in meshes}
        paths: dict[str, str] = {}

        def path(k: str) -> str:
            if k not in paths:
                up = parent[k]
                paths[k] = f"{path(up) if up else '/world/walker'}/{k}"
            return paths[k]

        order = sorted(meshes, key=lambda k: path(k).count("/"))  # parents first
        self._segments = {k: self.scene.add_mesh_trimesh(path(k), meshes[k]) for k in order}
        self.segment_paths = {k: paths[k] for k in order}
        names = list(self._segments)
        self._parent_index = np.array([names.index(parent[k]) if parent[k] else -1
                                       for k in names])
        self._local = (np.full((len(names), 3), np.nan), np.full((len(names), 4), np.nan))
        self.body = body
        self._body_time = time.monotonic()

    @property
    def skinned(self) -> SkinnedView | None:
        """The skinned body shown (the newest), or None with the rigid segments."""
        return None if self._swap is None else self._swap.current

    @property
    def bodies_shown(self) -> list[SkinnedView]:
        """Every skinned body in the scene: after a body change the old one stays
        ``app.skinned_view.HOLD`` seconds after the new one was added (newest last)."""
        return [] if self._swap is None else self._swap.shown

    @property
    def segment_names(self) -> list[str]:
        """The segments whose poses move the walker (all of them for the skinned body,
        whose bones follow every segment)."""
        if self.skinned is not None:
            return sorted(character.SEGMENTS)
        return sorted(self._segments)

    @property
    def segment_nodes(self) -> dict[str, object]:
        """The scene node of each segment (its pose is relative to its parent node)."""
        return dict(self._segments)

    def clear_footprints(self) -> None:
        self._footprints.clear()
        if self.prints is not None:
            self.prints.visible = False

    @property
    def footprints(self) -> np.ndarray:
        """The footprints' world positions as drawn, ``(n, 3)`` [m]."""
        if self.prints is None or not len(self._footprints):
            return np.zeros((0, 3))
        return np.asarray(self.prints.batched_positions, dtype=float)

    def _add_footprint(self, s: Snapshot) -> None:
        """A print of the foot that just landed (world position and yaw,
        ``app.footprints``); the prints made on another slope are dropped: the ground
        re-tilts about the walker after a slope change and they would float above it or
        sink into it (issue 18)."""
        if self._prints_slope != float(s.slope):
            self._footprints.clear()
        self._prints_slope = float(s.slope)
        self._footprints.add(s)
        pos, wxyz = self._footprints.arrays()
        self.prints = draw_plates(self.scene, self.prints, "/world/footprints",
                                  self._print_mesh, pos, wxyz,
                                  batched_colors=(120, 120, 150), cast_shadow=False)
        self.prints.visible = self.view.footprints

    # -- frame -------------------------------------------------------------------------
    def update(self, frame, view: View | None = None) -> None:
        """Push one frame (an ``app.loop.Frame``) to every client."""
        s: Snapshot = frame.snapshot
        view = self.view if view is None else view
        if view.footprints != self.view.footprints and self.prints is not None:
            self.prints.visible = view.footprints
        self.view = view
        if frame.pose is not None:
            self.last_pose = frame.pose
        changed = self._changed
        with self.server.atomic():
            if self._swap is not None:
                self._swap.want(s.body)  # skinned off this thread, shown when ready
            elif s.body != self.body and time.monotonic() - self._body_time > 0.5:
                self._build_body(s.body)
            if view.follow:  # the pelvis over the origin, the ground below it at z = 0
                self.offset, position, wxyz = self.camera.place(s, view.turn)
                changed.set(self.root, "position", position)
                changed.set(self.root, "wxyz", wxyz)
            ground_at, ground_wxyz = ground_pose(s)  # re-centred under the walker
            changed.set(self.ground, "position", ground_at)
            changed.set(self.ground, "wxyz", ground_wxyz)
            if self.last_pose is not None:
                self._update_walker(self.last_pose)
            self._update_overlay(s, frame, view.overlay)
            self._update_push(s)
            self.planned.show(frame.plan, float(s.slope), view.footprints)
            if frame.fallen:
                self.clear_footprints()
            elif frame.new_footprint is not None and s.stride > 0 and view.footprints:
                self._add_footprint(s)
            elif len(self._footprints) and self._prints_slope != float(s.slope):
                self.clear_footprints()

    def _update_walker(self, pose: character.Pose) -> None:
        """The skinned body's bones, or each rigid segment's pose relative to its parent
        node (only what changed is sent)."""
        if self._swap is not None:
            self._swap.update(pose)
            self.body = self._swap.current.body
            self.errors.extend(self._swap.errors)
            self._swap.errors.clear()
            return
        names = list(self._segments)
        if not all(k in pose.segments for k in names):
            return
        P = np.array([pose.segments[k][0] for k in names], dtype=float)
        Q = np.array([pose.segments[k][1] for k in names], dtype=float)
        up = self._parent_index
        child = up >= 0
        p, q = P.copy(), Q.copy()
        inv = qconj(Q[up[child]])
        p[child] = qrot(inv, P[child] - P[up[child]])
        q[child] = qmul(inv, Q[child])
        last_p, last_q = self._local
        moved = ~(np.abs(p - last_p).max(axis=1) < 1e-9)
        turned = ~(np.abs(q - last_q).max(axis=1) < 1e-9)
        for i in np.flatnonzero(moved | turned):
            h = self._segments[names[i]]
            if moved[i]:
                h.position = p[i]
            if turned[i]:
                h.wxyz = q[i]
        self._local = (np.where(moved[:, None], p, last_p), np.where(turned[:, None], q, last_q))

    def _update_overlay(self, s: Snapshot, frame, on: bool) -> None:
        """The pendulums every frame, with the body; the skeleton (21 joints: messages ten
        clients pay for), CoPs and ground reactions at ``OVERLAY_RATE``.  All of them are
        bones (``app.scene_lines``), which the browser shows at the instant of the body's
        bones: the skeleton is at most one frame older than the body."""
        for h in (self.legs, self.cop, self.grf):
            self._changed.set(h, "visible", bool(on))
        if self.skinned is not None:
            self.skinned.show_skeleton(bool(on))
        if not on:
            return
        self.legs.update(np.array([frames.stance_foot(s), frames.swing_foot(s),
                                   frames.pelvis(s), frames.torso_point(s, s.body.h3)]))
        now = s.time  # walker time: offline recordings get the same rate as the live view
        if 0.0 <= now - self._overlay_time < 1.0 / OVERLAY_RATE - 1e-9:
            return
        self._overlay_time = now
        if self.skinned is not None and self.last_pose is not None:
            self.skinned.draw_skeleton(self.last_pose)
        weight = s.body.mass * _gravity(s)
        w = frame.wrenches()
        if w is not None:  # the model's ground reactions: 1 m per body weight
            cops = np.array([w["cop_stance"], w["cop_swing"]])
            forces = (w["grf_stance"], w["grf_swing"])
            tips = [c + F / weight for c, F in zip(cops, forces, strict=True)]
        else:  # an estimate: from each CoP toward the CoM, split by the load share
            cops = frames.world_point(s, [(*s.cop_stance, 0.0), (*s.cop_swing, 0.0)])
            share = s.stride_time / s.t_ds if s.stride_time < s.t_ds and s.t_ds > 0 else 1.0
            c = frames.com(s)
            tips = []
            for cop, k in zip(cops, (share, 1.0 - share), strict=True):
                d = c - cop
                n = float(np.linalg.norm(d))
                tips.append(cop + (0.5 * k / n) * d if n > 1e-9 else cop)
        self.cop.update(np.asarray(cops, dtype=float))
        self.grf.update(np.array([cops[0], tips[0], cops[1], tips[1]], dtype=float))

    def _update_push(self, s: Snapshot) -> None:
        F = np.asarray(s.push, dtype=float)
        acting = bool(np.any(F != 0.0))
        self._changed.set(self.push_arrow, "visible", acting)
        if not acting:
            return
        weight = s.body.mass * _gravity(s)
        target = frames.torso_point(s, _push_height(s))
        Fw = frames.world_vector(s, (F[0], F[1], 0.0))
        n = max(float(np.linalg.norm(Fw)), 1e-9)
        length = min(max(0.5 * n / (0.1 * weight), 0.15), 1.5)
        self.push_arrow.update(np.array([[target - Fw / n * length, target]]))
