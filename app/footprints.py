"""``Footprints``: the last few footprints of the walk, where and how each foot landed.

A footprint is taken from the snapshot of a stride start (the foot that just landed is the
stance foot): its world position ``threelp.frames.stance_foot(s)`` and its orientation in
the ground plane, the yaw ``frames.foot_yaws(s)[0]`` about the slope normal::

    R = stride_to_world(heading, slope) Rz(yaw - heading)                          (1)

(``heading = frames.heading(s)``: the slope rises along the stride's heading; on flat
ground ``R = Rz(yaw)``).  At most ``n`` are kept (the oldest are dropped), so drawing
them costs the same after an hour as after a minute; they are sent once per stride.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

from threelp import frames
from threelp.rotation import from_matrix
from threelp.walker import Snapshot

__all__ = ["Footprints", "draw_plates", "footprint"]


def _rz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def footprint(s: Snapshot) -> tuple[np.ndarray, np.ndarray]:
    """``(position, wxyz)`` of the stance foot of ``s``: world point [m] and the unit
    quaternion of eq. (1)."""
    heading = frames.heading(s)
    yaw = frames.foot_yaws(s)[0]
    R = frames.stride_to_world(heading, s.slope) @ _rz(yaw - heading)
    return frames.stance_foot(s), from_matrix(R)


class Footprints:
    """A bounded record of footprints (``add`` once per stride, ``arrays`` to draw)."""

    def __init__(self, n: int) -> None:
        if n < 1:
            raise ValueError(f"footprints: n = {n}, at least 1")
        self.n = int(n)
        self._prints: deque[tuple[np.ndarray, np.ndarray]] = deque(maxlen=self.n)

    def __len__(self) -> int:
        return len(self._prints)

    def clear(self) -> None:
        self._prints.clear()

    def add(self, s: Snapshot) -> None:
        """Record the footprint of the stance foot of ``s`` (a stride's first snapshot)."""
        self._prints.append(footprint(s))

    def arrays(self) -> tuple[np.ndarray, np.ndarray]:
        """Positions (k, 3) [m] and orientations (k, 4) (wxyz), float32, oldest first."""
        if not self._prints:
            return np.zeros((0, 3), np.float32), np.zeros((0, 4), np.float32)
        pos = np.array([p for p, _ in self._prints], dtype=np.float32)
        wxyz = np.array([q for _, q in self._prints], dtype=np.float32)
        return pos, wxyz


def draw_plates(scene, handle, name: str, mesh: tuple[np.ndarray, np.ndarray],
                pos: np.ndarray, wxyz: np.ndarray, **style):
    """The batched plates ``handle`` (or ``None``) moved to ``pos`` (n, 3) / ``wxyz``
    (n, 4): the same node updated in place, a new one (``style`` passed to
    ``add_batched_meshes_simple``) when there is none or the count changed.  Returns the
    handle drawn."""
    if handle is not None and len(pos) == len(handle.batched_positions):
        handle.batched_positions = pos
        handle.batched_wxyzs = wxyz
        return handle
    if handle is not None:
        handle.remove()
    v, f = mesh
    return scene.add_batched_meshes_simple(name, v, f, batched_wxyzs=wxyz,
                                           batched_positions=pos, **style)
