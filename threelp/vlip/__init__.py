"""Seed 002: the (variable-length) 3D linear inverted pendulum, HZD and Poincaré analysis.

Chevallereau, Razavi, Six, Aoustin, Grizzle, *Self-synchronization and self-stabilization of
3D bipedal walking gaits* (sections II–IV and the appendix). A point mass on massless
telescoping legs with a passive stance ankle; virtual constraints make the CoM height
``z^d = z0 - a S_a(X, Y)`` (eq. 46) and place the swing foot so that every step starts at the
same ``(X0, Y0)``; the swing foot lands on the ellipse ``S_a = 0`` whose shape ``C`` decides
the synchronization of the sagittal and frontal motions (eqs. 29–45), and ``a > 0`` turns it
into asymptotic stability (section IV-E).

    orbit = periodic_orbit(C=1.1, T=0.7, a=0.02, z0=0.7)
    return_map_eigenvalues(orbit).eigenvalues      # all inside the unit circle
    lambda_L(1.1, 0.7, 0.7)                          # eq. (42), the 3D LIP
    sim = simulate(orbit, (0.05, 0.0), steps=20)     # converging pre-impact states
    stability_map(C=np.linspace(0.9, 2.5, 40), T=np.linspace(0.4, 1, 40), a=0.02)

Modules: ``switching`` (eqs. 26–31), ``constraints`` (eq. 46, Fig. 8), ``pendulum`` (eqs.
24–25, 35–37), ``stance`` (the batched single-support integrator), ``orbit`` (section IV-D),
``path`` (cheap CoM paths for drawing), ``swing`` (eqs. 32–34), ``poincare`` (eqs. 40–45),
``simulate`` (Figs. 5, 18–20), ``stability`` (Figs. 6, 10, 11).
"""

from threelp.vlip.constraints import HeightConstraint, correction_slope, z_cor
from threelp.vlip.orbit import PeriodicOrbit, lip_periodic_velocities, periodic_orbit
from threelp.vlip.path import PathSample, StepPath
from threelp.vlip.pendulum import (
    M_XY,
    angular_momenta,
    lip_flow,
    omega,
    orbital_energies,
    synchronization_measure,
    velocities,
    zero_dynamics,
)
from threelp.vlip.poincare import (
    COORDINATES,
    ReturnMapEigenvalues,
    lambda_L,
    return_map,
    return_map_eigenvalues,
    synchronization_interval,
)
from threelp.vlip.simulate import Simulation, simulate
from threelp.vlip.stability import StabilityMap, stability_map
from threelp.vlip.stance import STATUS, StanceBatch, integrate_stance
from threelp.vlip.swing import SwingFoot
from threelp.vlip.switching import SwitchingManifold, support_change

__all__ = [
    "COORDINATES",
    "M_XY",
    "STATUS",
    "HeightConstraint",
    "PathSample",
    "PeriodicOrbit",
    "ReturnMapEigenvalues",
    "Simulation",
    "StabilityMap",
    "StanceBatch",
    "StepPath",
    "SwingFoot",
    "SwitchingManifold",
    "angular_momenta",
    "correction_slope",
    "integrate_stance",
    "lambda_L",
    "lip_flow",
    "lip_periodic_velocities",
    "omega",
    "orbital_energies",
    "periodic_orbit",
    "return_map",
    "return_map_eigenvalues",
    "simulate",
    "stability_map",
    "support_change",
    "synchronization_interval",
    "synchronization_measure",
    "velocities",
    "z_cor",
    "zero_dynamics",
]
