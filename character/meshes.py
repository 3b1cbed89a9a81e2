"""``segment_meshes(body)``: one simple mesh per skeleton segment, in the segment's frame.

Built once per body with trimesh; the app and the glTF writer only move them.  Each mesh
lives in its segment's local frame (``character.conversion``: origin at the proximal
joint, x forward, y left, z up in the neutral pose), so a world vertex is
``rotate(quaternion) @ v + position``.

- ``thigh_*``, ``shank_*``: capsules from the joint down to the next joint (radius a
  share of the segment length);
- ``foot_*``: a box from heel to toe, sole at ``-ankle_height``, plus nothing else;
- ``pelvis``: a capsule across the hips; ``torso``: a box from the pelvis up to the neck;
  ``head``: a sphere above the neck.

Dimensions are shares of the body height (De Leva-like widths, not measured).  Faces are
coloured per body part (``COLORS``: left blue, right red).
"""

from __future__ import annotations

import numpy as np
import trimesh

from threelp.body import Body

__all__ = ["COLORS", "segment_meshes"]

# RGBA per body part (left blue, right red, like the plots); also the glTF materials
COLORS = {"pelvis": (140, 140, 153, 255), "torso": (140, 140, 153, 255),
          "head": (230, 191, 153, 255), "left": (64, 115, 217, 255),
          "right": (217, 77, 64, 255)}


def _capsule_down(length: float, radius: float) -> trimesh.Trimesh:
    """A capsule along ``-z`` whose sphere centres sit at 0 and ``-length``."""
    m = trimesh.creation.capsule(height=length, radius=radius, count=[12, 12])
    m.apply_translation([0.0, 0.0, -length / 2])
    return m


def segment_meshes(body: Body) -> dict[str, trimesh.Trimesh]:
    """Meshes [m] keyed by segment name (``character.SEGMENTS``), local frames."""
    H = body.height
    out: dict[str, trimesh.Trimesh] = {}
    w = body.pelvis_width
    pelvis = trimesh.creation.capsule(height=w, radius=0.045 * H, count=[12, 12])
    pelvis.apply_transform(trimesh.transformations.rotation_matrix(np.pi / 2, [1, 0, 0]))
    out["pelvis"] = pelvis
    trunk = body.trunk_length
    torso = trimesh.creation.box(extents=[0.12 * H, 0.19 * H, 0.8 * trunk])
    torso.apply_translation([0.0, 0.0, 0.1 * trunk + 0.4 * trunk])
    out["torso"] = torso
    r_head = 0.42 * body.head_length
    head = trimesh.creation.icosphere(subdivisions=2, radius=r_head)
    head.apply_translation([0.0, 0.0, body.head_length - r_head])
    out["head"] = head
    toe = body.foot_length - body.heel_length
    for side in ("left", "right"):
        out["thigh_" + side] = _capsule_down(body.thigh_length, 0.035 * H)
        out["shank_" + side] = _capsule_down(body.shank_length, 0.026 * H)
        fh = 0.6 * body.ankle_height
        foot = trimesh.creation.box(extents=[body.foot_length, 0.055 * H, fh])
        foot.apply_translation([(toe - body.heel_length) / 2, 0.0,
                                -body.ankle_height + fh / 2])
        out["foot_" + side] = foot
    for name, m in out.items():
        part = name.split("_")[-1] if "_" in name else name
        m.visual.face_colors = COLORS[part]
    return out
