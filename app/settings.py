"""What a person can set, in the units the GUI and the CLI show, and its conversion to physics.

``SPECS`` lists every numeric setting once (label, unit, range, step, default, help): the
GUI builds its sliders from it and the CLI its flags, so both offer the same ranges
(DESIGN.md, "Ranges the authors' GUI offered").  ``Settings`` is a frozen record of GUI
values; ``Settings.parameters()`` turns it into a ``threelp.walker.GaitParameters``
(SI units, radians, newtons).  ``validate(name, value)`` raises ``ParameterError`` naming
the setting and its range.

The step-frequency range scales with height as ``[1, 3] x sqrt(1.7 / height)`` steps/s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from threelp.body import Body
from threelp.errors import ParameterError, check_range
from threelp.gait import SCENARIOS
from threelp.walker import GaitParameters

__all__ = [
    "PRESETS",
    "SCENARIO_CHOICES",
    "SPECS",
    "Settings",
    "Spec",
    "frequency_range",
    "preset_body",
    "validate",
]

G0 = 9.81  # [m/s^2]: 100 % gravity


@dataclass(frozen=True)
class Spec:
    """One numeric setting: ``label`` [``unit``] in ``[low, high]`` by ``step``."""

    name: str
    label: str
    unit: str
    low: float
    high: float
    step: float
    default: float
    help: str


SPECS: dict[str, Spec] = {s.name: s for s in (
    Spec("mass", "Mass", "kg", 1.0, 150.0, 0.5, 70.0, "body mass (human preset)"),
    Spec("height", "Height", "m", 0.3, 2.5, 0.01, 1.7, "body height (human preset)"),
    Spec("speed", "Speed", "m/s", -2.0, 2.0, 0.01, 1.0, "walking speed, negative: backward"),
    Spec("step_frequency", "Step frequency", "steps/s", 1.0, 3.0, 0.01, 1.7,
         "steps per second; the range scales with sqrt(1.7 m / height)"),
    Spec("double_support", "Double support", "%", 0.0, 40.0, 0.5, 15.0,
         "share of each step spent on both feet"),
    Spec("step_width", "Step width", "% pelvis", 0.0, 300.0, 1.0, 100.0,
         "imposed lateral foot distance (when 'natural width' is off)"),
    Spec("clearance", "Clearance", "% leg", 0.0, 20.0, 0.5, 5.0,
         "swing-foot ground clearance, % of leg length"),
    Spec("slope", "Slope", "deg", -20.0, 20.0, 0.5, 0.0, "ground slope, positive uphill"),
    Spec("drag", "Drag", "% weight", -20.0, 20.0, 0.5, 0.0,
         "horizontal force on the torso, positive forward"),
    Spec("torso_angle", "Torso angle", "deg", -30.0, 60.0, 1.0, 0.0,
         "torso lean from the vertical, positive forward"),
    Spec("gravity", "Gravity", "%", 20.0, 200.0, 1.0, 100.0, "gravity, % of 9.81 m/s^2"),
    Spec("input_cost", "Input cost", "log10", -4.0, 4.0, 0.1, 0.0,
         "controller hip-torque cost (DLQR), log10"),
)}

PRESETS = ("human", "ijrr_adult", "ijrr_kid")
PRESET_SIZE = {"ijrr_adult": (70.0, 1.7), "ijrr_kid": (30.0, 1.0)}
SCENARIO_CHOICES = ("custom", *SCENARIOS)


def frequency_range(height: float) -> tuple[float, float]:
    """Step-frequency slider range [steps/s] for ``height`` [m]."""
    k = math.sqrt(1.7 / height)
    return SPECS["step_frequency"].low * k, SPECS["step_frequency"].high * k


def validate(name: str, value: float, height: float = 1.7) -> float:
    """``value`` as a float, or ``ParameterError`` naming the setting and its range."""
    spec = SPECS[name]
    low, high = (frequency_range(height) if name == "step_frequency"
                 else (spec.low, spec.high))
    return check_range(name, value, round(low, 4), round(high, 4), spec.unit)


def preset_body(preset: str, mass: float, height: float) -> Body:
    """The body of ``preset`` ("human" scales with ``mass`` [kg] and ``height`` [m])."""
    if preset == "human":
        return Body.human(mass, height)
    if preset == "ijrr_adult":
        return Body.ijrr_adult()
    if preset == "ijrr_kid":
        return Body.ijrr_kid()
    raise ParameterError("preset", preset, reason=f"one of {', '.join(PRESETS)}")


@dataclass(frozen=True)
class Settings:
    """GUI values (units of ``SPECS``) plus the choices that are not numbers."""

    mass: float = 70.0
    height: float = 1.7
    speed: float = 1.0
    step_frequency: float = 1.7
    double_support: float = 15.0
    step_width: float = 100.0
    natural_width: bool = True
    clearance: float = 5.0
    slope: float = 0.0
    drag: float = 0.0
    torso_angle: float = 0.0
    gravity: float = 100.0
    input_cost: float = 0.0
    preset: str = "human"
    scenario: str = "custom"

    def with_(self, **changes: object) -> Settings:
        return replace(self, **changes)  # type: ignore[arg-type]

    def validated(self) -> Settings:
        """Raise ``ParameterError`` for any value outside its range; return ``self``."""
        if self.preset not in PRESETS:
            raise ParameterError("preset", self.preset, reason=f"one of {', '.join(PRESETS)}")
        if self.scenario not in SCENARIO_CHOICES:
            raise ParameterError("scenario", self.scenario,
                                 reason=f"one of {', '.join(SCENARIO_CHOICES)}")
        for f in fields(self):
            if f.name in SPECS:
                validate(f.name, getattr(self, f.name), self.height)
        return self

    def body(self) -> Body:
        return preset_body(self.preset, self.mass, self.height)

    def parameters(self) -> GaitParameters:
        """The physics parameters (SI units) of these settings."""
        body = self.body()
        g = self.gravity / 100.0 * G0
        width = None if self.natural_width else self.step_width / 100.0 * body.pelvis_width
        return GaitParameters(
            body=body, speed=float(self.speed), step_frequency=float(self.step_frequency),
            ds_fraction=self.double_support / 100.0, step_width=width,
            torso_angle=math.radians(self.torso_angle), slope=math.radians(self.slope),
            drag=self.drag / 100.0 * body.mass * g, gravity=g, input_cost=float(self.input_cost))

    @property
    def clearance_fraction(self) -> float:
        return self.clearance / 100.0
