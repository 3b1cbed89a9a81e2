"""threelp: the 3LP walking model in closed form (seeds 000 and 001) and seed 002's VLIP.

Public names: ``Body``, ``Model``, ``transition``, ``stride_flow``, ``relaxed_stride_time``,
``singular_values``, ``periodic_gait``, ``Gait``, ``scenario``, ``TimeProjection``,
``Walker``, ``GaitParameters``, ``WalkerBatch``, the error classes, and the modules
``vlip`` (seed 002), ``wrenches`` and ``energetics``.  See README.md for a tour.
"""

from threelp import energetics, vlip, wrenches
from threelp.body import Body
from threelp.control import TimeProjection
from threelp.errors import (
    ControlError,
    FallError,
    GaitError,
    ModelError,
    ParameterError,
    ThreeLPError,
)
from threelp.flow import StrideFlow, stride_flow, transition
from threelp.gait import Gait, periodic_gait
from threelp.model import Model
from threelp.parameters import GaitParameters
from threelp.pushes import Push
from threelp.scenarios import SCENARIOS, scenario
from threelp.snapshot import Snapshot, StepPlan, WalkerState
from threelp.symmetry import D_matrix, relaxed_stride_time, singular_values
from threelp.walker import Walker
from threelp.walker_batch import WalkerBatch

__all__ = [
    "SCENARIOS",
    "Body",
    "ControlError",
    "D_matrix",
    "FallError",
    "Gait",
    "GaitError",
    "GaitParameters",
    "Model",
    "ModelError",
    "ParameterError",
    "Push",
    "Snapshot",
    "StepPlan",
    "StrideFlow",
    "ThreeLPError",
    "TimeProjection",
    "Walker",
    "WalkerBatch",
    "WalkerState",
    "energetics",
    "periodic_gait",
    "relaxed_stride_time",
    "scenario",
    "singular_values",
    "stride_flow",
    "transition",
    "vlip",
    "wrenches",
]
