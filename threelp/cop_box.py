"""The stance foot's CoP box on the time-projection corrections (a mixin of
``TimeProjection``): the ankle corrections at the start (``U_a``) and the end (``U_a +
V_a``) of single support keep the CoP within ``N x [-l/2, l/2]`` (sagittal) and
``N x [-0.2 l, 0.2 l]`` (lateral) of the ankle, ``l`` the foot length and ``N`` the
normal load (``TimeProjection.cop_limits`` holds the torque bounds [N m]).
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

from threelp.errors import check_array

if TYPE_CHECKING:
    from threelp.gait import Gait

__all__ = ["CopBox"]


class CopBox:
    """``within_bounds``, ``clip`` and the box bounds of the free variables."""

    gait: Gait
    cop_limits: tuple[float, float] | None

    def _cop_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds on the ankle corrections at the start and end of single support
        ``[sag0, lat0, sag1, lat1]`` [N m]: the CoP stays within ``N x [-l/2, l/2]``
        (sagittal) and ``N x [-0.2 l, 0.2 l]`` (lateral) of the ankle."""
        box = self.__dict__.get("_box")
        if box is None:
            R = self.gait.R
            half = np.array(self.cop_limits * 2)
            nominal = np.array([R[2], R[3], R[2] + R[6], R[3] + R[7]])
            box = self.__dict__["_box"] = (-half - nominal, half - nominal)
        return box

    def cop_bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """``(lo, hi)`` [N m] of the ankle corrections ``[sag0, lat0, sag1, lat1]`` at the
        start and end of single support that keep the CoP inside the foot (``_cop_box``;
        the hip-only design has no ankle inputs: zero)."""
        if self.cop_limits is None:
            return np.zeros(4), np.zeros(4)
        lo, hi = self._cop_box()
        return lo.copy(), hi.copy()

    def within_bounds(self, dU: np.ndarray) -> bool:
        """Whether the correction ``dU`` (8) keeps the stance CoP inside the foot."""
        return self._within(check_array("dU", dU, shape=(8,)))

    def _within(self, dU: np.ndarray) -> bool:
        if self.cop_limits is None:
            return True
        lo, hi = self._cop_box()
        z = np.array([dU[2], dU[3], dU[2] + dU[6], dU[3] + dU[7]])
        return bool(np.all(z >= lo - 1e-9) and np.all(z <= hi + 1e-9))

    def clip(self, dU: np.ndarray) -> np.ndarray:
        """``dU`` with the stance CoP at both ends of single support clipped to the foot."""
        return self._clip(check_array("dU", dU, shape=(8,)))

    def _clip(self, dU: np.ndarray) -> np.ndarray:
        if self.cop_limits is None:
            return dU
        lo, hi = self._cop_box()
        z0 = np.minimum(np.maximum(dU[2:4], lo[0:2]), hi[0:2])
        z1 = np.minimum(np.maximum(dU[2:4] + dU[6:8], lo[2:4]), hi[2:4])
        out = dU.copy()
        out[2:4], out[6:8] = z0, z1 - z0
        return out

    def _bounds(self, free: list[int]) -> tuple[np.ndarray, np.ndarray]:
        """Box on the free variables (hip constants free; ankle start/end CoP corrections
        inside the foot, see ``_cop_box``)."""
        lo = np.full(len(free), -np.inf)
        hi = np.full(len(free), np.inf)
        if self.cop_limits is None:
            return lo, hi
        clo, chi = self._cop_box()
        for i, j in enumerate(free):
            k = {2: 0, 3: 1, 6: 2, 7: 3}.get(j)
            if k is not None:
                lo[i], hi[i] = clo[k], chi[k]
        return lo, hi
