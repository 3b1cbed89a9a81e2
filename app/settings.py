"""What a person can set, in the units the GUI and the CLI show, and its conversion to physics.

``SPECS`` is the one range table of the app: every number a person can set (the walk's
settings, the push, playback, crowd and export values, the VLIP/HZD and Analysis panels'
parameters) once, with label, unit, range, step, default and help.  The GUI builds its
sliders from it, the CLI its flags, the loop and the panels clamp and validate with it
(``bounds``, ``clamp``, ``validate``), so every place offers the same ranges
(docs/facts.md, "Ranges the authors' GUI offered").  ``SETTINGS`` names the entries
that are fields of ``Settings``, the frozen record of the walk's GUI values;
``Settings.parameters()`` turns it into a ``threelp.walker.GaitParameters`` (SI units,
radians, newtons).

The step-frequency range scales with height: ``[1, 3] x sqrt(1.7 m / height)`` steps/s
(``bounds("step_frequency", height)``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, fields, replace

from threelp.body import Body
from threelp.errors import ParameterError, check_range
from threelp.scenarios import SCENARIOS
from threelp.walker import GaitParameters

__all__ = [
    "PRESETS",
    "PRESET_SIZE",
    "REFERENCE_HEIGHT",
    "SCENARIO_CHOICES",
    "SETTINGS",
    "SPECS",
    "Settings",
    "Spec",
    "bounds",
    "clamp",
    "frequency_range",
    "preset_body",
    "validate",
]

G0 = 9.81  # [m/s^2]: 100 % gravity
REFERENCE_HEIGHT = 1.7  # [m]: the step-frequency range is given for this height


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

    @property
    def title(self) -> str:
        """The GUI label ``"Label [unit]"``."""
        return f"{self.label} [{self.unit}]" if self.unit else self.label


SPECS: dict[str, Spec] = {s.name: s for s in (
    # the walk (fields of Settings)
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
    # pushes, playback, crowd, export, server
    Spec("push_magnitude", "Magnitude", "% weight", 0.0, 30.0, 0.5, 8.0,
         "push force on the torso, % of body weight"),
    Spec("push_duration", "Duration", "s", 0.05, 1.0, 0.05, 0.2, "how long the push acts"),
    Spec("push_timing", "Start", "% of step", 0.0, 100.0, 1.0, 30.0,
         "when in the next stride the push starts"),
    # steering (app.steering)
    Spec("turn_rate", "Turn rate", "deg/s", -90.0, 90.0, 1.0, 0.0,
         "left +; walked within the per-step turn limit (30 deg a step, less when fast)"),
    Spec("route_size", "Route size", "m", 1.0, 10.0, 0.1, 2.0,
         "circle radius; half the square's side; the figure eight's end radius"),
    Spec("rate", "Real-time factor", "x", 0.2, 2.0, 0.05, 1.0, "walker time per wall time"),
    Spec("crowd", "Walkers", "", 1.0, 100.0, 1.0, 20.0, "walkers in the crowd"),
    Spec("export_seconds", "Clip length", "s", 0.1, 120.0, 0.1, 10.0, "length of the clip"),
    Spec("export_fps", "Frames per second", "1/s", 1.0, 240.0, 1.0, 60.0,
         "frames per second of the clip"),
    Spec("fps", "Display rate", "1/s", 1.0, 240.0, 1.0, 60.0, "display frames per second"),
    # the VLIP/HZD panel (seed 002)
    Spec("vlip_C", "C (ellipse)", "", 0.9, 2.5, 0.01, 1.1,
         "switching ellipse parameter, eqs. 29-31"),
    Spec("vlip_a", "a", "m", 0.0, 0.05, 0.001, 0.02,
         "CoM height oscillation amplitude, eq. 46"),
    Spec("vlip_T", "T", "s", 0.4, 1.0, 0.01, 0.7, "step duration"),
    Spec("vlip_z0", "z0", "m", 0.4, 1.2, 0.01, 0.7, "nominal CoM height"),
    Spec("vlip_S", "S", "m", 0.1, 0.8, 0.01, 0.3, "step length (display, energy)"),
    Spec("vlip_D", "D", "m", 0.05, 0.4, 0.01, 0.15, "step width (display, energy)"),
    Spec("vlip_push", "push dXdot, dYdot", "1/s", -3.0, 3.0, 0.01, 0.1,
         "velocity change added at the next support change"),
    Spec("vlip_map_n", "grid points per axis", "", 4.0, 40.0, 1.0, 12.0,
         "stability map resolution"),
    # the Analysis panel (seed 000)
    Spec("analysis_grid", "Grid size", "", 10.0, 40.0, 1.0, 30.0,
         "efficiency map resolution (speed x step frequency)"),
)}


def frequency_range(height: float) -> tuple[float, float]:
    """Step-frequency range [steps/s] for ``height`` [m]: ``[1, 3] x sqrt(1.7 / height)``."""
    k = math.sqrt(REFERENCE_HEIGHT / height)
    return SPECS["step_frequency"].low * k, SPECS["step_frequency"].high * k


def bounds(name: str, height: float = REFERENCE_HEIGHT) -> tuple[float, float]:
    """``(low, high)`` of ``SPECS[name]``; the step frequency's scaled to ``height`` [m]."""
    if name == "step_frequency":
        return frequency_range(height)
    spec = SPECS[name]
    return spec.low, spec.high


def clamp(name: str, value: object, height: float = REFERENCE_HEIGHT,
          fallback: float | None = None) -> float:
    """``value`` clamped into ``bounds(name, height)``; a value that is not a finite number
    becomes ``fallback`` (default: the spec's default), clamped too."""
    low, high = bounds(name, height)
    try:
        v = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        v = math.nan
    if not math.isfinite(v):
        v = SPECS[name].default if fallback is None else float(fallback)
    return min(max(v, low), high)


def validate(name: str, value: float, height: float = REFERENCE_HEIGHT) -> float:
    """``value`` as a float, or ``ParameterError`` naming the setting and its range."""
    low, high = bounds(name, height)
    return check_range(name, value, round(low, 4), round(high, 4), SPECS[name].unit)


PRESETS = ("human", "ijrr_adult", "ijrr_kid")
PRESET_SIZE = {"ijrr_adult": (70.0, 1.7), "ijrr_kid": (30.0, 1.0)}
SCENARIO_CHOICES = ("custom", *SCENARIOS)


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

    mass: float = SPECS["mass"].default
    height: float = SPECS["height"].default
    speed: float = SPECS["speed"].default
    step_frequency: float = SPECS["step_frequency"].default
    double_support: float = SPECS["double_support"].default
    step_width: float = SPECS["step_width"].default
    natural_width: bool = True
    clearance: float = SPECS["clearance"].default
    slope: float = SPECS["slope"].default
    drag: float = SPECS["drag"].default
    torso_angle: float = SPECS["torso_angle"].default
    gravity: float = SPECS["gravity"].default
    input_cost: float = SPECS["input_cost"].default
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
        for name in SETTINGS:
            validate(name, getattr(self, name), self.height)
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


#: The entries of ``SPECS`` that are fields of ``Settings`` (the walk's numeric settings).
SETTINGS: tuple[str, ...] = tuple(f.name for f in fields(Settings) if f.name in SPECS)
