"""Closed-form maps of a stride whose single support lasts ``tau`` (``threelp.stepping``).

In single support time enters the phase equations only through the ramp ``(s / tau) V``
(``threelp.model``), so the flow of a stride with single support ``tau`` is the flow of the
unit stride (``t_ss = 1``) applied to ``R`` with ``V / tau``:

    Phi_tau(s; s0) y = Phi_1(s; s0) S_tau y,    S_tau = diag(1, .., 1 / tau (the V entries), .., 1)

(``tests/threelp/test_stepping.py`` checks it against the flows built for ``tau``).  Double
support does not depend on ``tau``.  Many candidates and samples are one batch of basis
evaluations (``flow.basis_batch``); with the swing hip's knot (``threelp.swing_knot``) the
map after the knot is the map from the knot composed with the map to it.
"""

from __future__ import annotations

import numpy as np

from threelp.flow import PhaseFlow, _extend, basis_batch, stride_flow
from threelp.model import Model
from threelp.swing_knot import knot_columns

__all__ = ["LandingMaps", "sample_elapsed"]


def sample_elapsed(s0: float, taus: np.ndarray, samples: int) -> np.ndarray:
    """Time (n, k) [s] from single-support time ``s0`` [s] to each of ``samples``
    constraint samples evenly spaced up to each candidate's landing at ``taus`` (n,) [s]
    (the last is the landing)."""
    return (taus - s0)[:, None] * (np.arange(1, samples + 1) / samples)[None, :]


class LandingMaps:
    """The maps of a ``StepPlanner`` (a mixin: ``_init_maps`` sets the unit stride's flow)."""

    t_ds: float

    def _init_maps(self, model: Model, ds: PhaseFlow | None) -> None:
        """The unit stride's single-support flow of ``model`` (with the gait's ``t_ds``)
        and the gait's double-support flow ``ds`` (``None``: no double support)."""
        unit = stride_flow(model, self.t_ds, 1.0).ss
        self.lam = np.asarray(unit.lam, dtype=float)
        nb = unit.M.shape[0]
        self.M = unit.M.reshape(nb, 312)
        self.N = unit.N.reshape(nb, 312)
        # the push force's columns (time-invariant: their N part is zero)
        self.M_force = unit.M.reshape(nb, 12, 26)[:, :, 20:22].reshape(nb, 24)
        self.ds = ds

    def maps(self, t: float, taus: np.ndarray, samples: int) -> np.ndarray:
        """``Phi`` (n, k, 12, 26) from stride time ``t`` to ``k`` samples evenly spaced up to
        the landing at single-support time ``tau`` for each candidate."""
        s0 = max(t - self.t_ds, 0.0)
        sig = sample_elapsed(s0, taus, samples).ravel()  # (n k,) time in single support
        Phi = self._from(t, sig, np.repeat(taus, samples))
        return Phi.reshape(len(taus), samples, 12, 26)

    def knot_maps(self, t: float, taus: np.ndarray, samples: int, knots: np.ndarray
                  ) -> tuple[np.ndarray, np.ndarray]:
        """``(Phi (n, k, 12, 26), Pw (n, k, 12, 2))``: ``maps`` with the swing hip's knot
        at single-support time ``knots`` (n,) [s] (``nan``: none) and the samples'
        sensitivity to its ramp ``W`` (``threelp.swing_knot``): after the knot,
        ``Phi(s; t) = Phi(s; s_k) [Phi(s_k; t); 0 I]``."""
        Phi = self.maps(t, taus, samples)
        Pw = np.zeros((*Phi.shape[:3], 2))
        s0 = max(t - self.t_ds, 0.0)
        el = sample_elapsed(s0, taus, samples)
        ek = knots - s0  # time in single support to the knot
        after = el > ek[:, None]  # (nan: never)
        if not after.any():
            return Phi, Pw
        i, j = np.nonzero(after)
        rows = np.flatnonzero(after.any(axis=1))
        K = np.zeros((len(taus), 12, 26))
        K[rows] = self._from(t, ek[rows], taus[rows])  # to the knot
        A = self._ss(knots[i], el[i, j] - ek[i], taus[i])  # from the knot on
        out = A[:, :, :12] @ K[i]
        out[:, :, 12:] += A[:, :, 12:]
        Phi[i, j] = out
        Pw[i, j] = knot_columns(A, knots[i], taus[i])
        return Phi, Pw

    def force_tail(self, t: float, taus: np.ndarray, samples: int,
                   t_offs: tuple[float, ...]) -> np.ndarray:
        """``D`` (m, n, k, 12, 2): at each of the samples of ``maps(t, taus, samples)``, the
        response to a unit push force acting from stride time ``t_offs[i]`` [s] on (zero at
        the samples before it): a force that stops at ``t_off`` moves the samples by
        ``(Phi[..., 20:22] - D) F`` (superposition: the flows are linear in the force).
        In single support the response depends on the time since ``t_off`` only (the
        force's columns of the unit flow do not depend on the phase time), so every tail
        that starts there is one batch of basis evaluations of those columns."""
        s0 = max(t - self.t_ds, 0.0)
        el = s0 + sample_elapsed(s0, taus, samples)  # (n, k) single-support time
        D = np.zeros((len(t_offs), *el.shape, 12, 2))
        in_ss = [self.ds is None or t_off >= self.t_ds for t_off in t_offs]
        for i, t_off in enumerate(t_offs):  # a tail from within the double support
            if not in_ss[i]:
                a, b = np.nonzero(el > 1e-12)
                D[i, a, b] = self._from(t_off, el[a, b], taus[a])[:, :, 20:22]
        rows = np.flatnonzero(in_ss)
        if rows.size:  # single-support time at which each of these tails starts
            s_off = np.array([t_offs[i] - self.t_ds for i in rows])[:, None, None]
            j, a, b = np.nonzero(el[None] > s_off + 1e-12)
            if j.size:
                sig = el[a, b] - s_off[j, 0, 0]
                f = basis_batch(np.broadcast_to(self.lam, (sig.size, self.lam.size)), sig)
                F = np.concatenate([f.reshape(sig.size, -1), np.ones((sig.size, 1))], axis=1)
                D[rows[j], a, b] = (F @ self.M_force).reshape(-1, 12, 2)
        return D

    def segment(self, a: float, b: float, tau: float) -> np.ndarray:
        """``Phi`` (12, 26) of a stride from stride time ``a`` to ``b`` [s] (``0 <= a <= b
        <= t_ds + tau``) when its single support lasts ``tau`` [s]."""
        if self.ds is not None and b <= self.t_ds:
            return self.ds.map(b - a, a)
        sig = b - self.t_ds - max(a - self.t_ds, 0.0)
        return self._from(a, np.array([sig]), np.array([tau]))[0]

    def _from(self, t: float, sig: np.ndarray, taus: np.ndarray) -> np.ndarray:
        """``Phi`` (m, 12, 26) from stride time ``t`` over ``sig`` (m,) [s] of single
        support (through the rest of double support first), the ramps over ``taus``."""
        if t < self.t_ds and self.ds is not None:
            Psi = _extend(self.ds.map(self.t_ds - t, t))
            return self._ss(0.0, sig, taus) @ Psi
        return self._ss(t - self.t_ds, sig, taus)

    def _ss(self, s0: float | np.ndarray, sig: np.ndarray, taus: np.ndarray) -> np.ndarray:
        """``Phi_1(s0 + sig; s0) S_tau`` (m, 12, 26) of the unit stride (module docstring)."""
        f = basis_batch(np.broadcast_to(self.lam, (sig.size, self.lam.size)), sig)
        F = np.concatenate([f.reshape(sig.size, -1), np.ones((sig.size, 1))], axis=1)
        Phi = F @ self.M
        if np.ndim(s0):
            Phi += s0[:, None] * (F @ self.N)
        elif s0 != 0.0:
            Phi += s0 * (F @ self.N)
        Phi = Phi.reshape(sig.size, 12, 26)
        Phi[:, :, 16:20] /= taus[:, None, None]  # S_tau: ramps over tau
        return Phi
