"""Body: human proportions (DESIGN.md numbers), Table 2 bodies, validation."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from threelp import Body, ParameterError


def test_human_70kg_170cm_matches_design_numbers() -> None:
    b = Body.human(70.0, 1.7)
    assert b.m1 == pytest.approx(45.675, abs=1e-9)
    assert b.m2 == pytest.approx(12.131, abs=1e-9)
    assert b.h1 == pytest.approx(0.891, abs=5e-4)
    assert b.h2 == pytest.approx(0.32, abs=0.005)  # Table 2
    assert b.h3 == pytest.approx(0.365, abs=5e-4)  # the authors' first version
    assert b.pelvis_width == pytest.approx(0.2)
    # leg inertia about its CoM: positive and below the point-mass moment about the hip
    assert 0.3 < b.leg_inertia < b.m2 * b.h2**2


def test_leg_segments_add_up_to_h1() -> None:
    for body in (Body.human(), Body.human(30, 1.0), Body.ijrr_adult(), Body.ijrr_kid()):
        assert body.thigh_length + body.shank_length + body.ankle_height == pytest.approx(
            body.h1, abs=1e-12)
        assert 0 < body.heel_length < body.foot_length


def test_table2_bodies() -> None:
    a, k = Body.ijrr_adult(), Body.ijrr_kid()
    assert (a.m1, a.m2, a.h1, a.h2, a.h3, a.pelvis_width, a.leg_inertia) == (
        45.7, 12.15, 0.89, 0.32, 0.36, 0.2, 0.0)
    assert (k.m1, k.m2, k.h1, k.h2, k.h3, k.pelvis_width) == (19.6, 5.2, 0.52, 0.19, 0.22, 0.12)


@pytest.mark.parametrize(("field", "value", "fragment"), [
    ("m1", 0.0, "m1 [kg] = 0.0"),
    ("m2", -1.0, "m2 [kg]"),
    ("h2", 0.95, "h2 [m] = 0.95 is outside the valid range [0, 0.89]"),
    ("h1", math.nan, "must be finite"),
    ("leg_inertia", -0.1, "leg_inertia"),
])
def test_invalid_fields_name_field_and_range(field: str, value: float, fragment: str) -> None:
    with pytest.raises(ParameterError) as err:
        Body.ijrr_adult().with_(**{field: value})
    assert fragment in str(err.value)
    assert err.value.name == field
    assert isinstance(err.value, ValueError)


@pytest.mark.parametrize(("mass", "height", "name"), [(0.5, 1.7, "mass"), (70, 5.0, "height")])
def test_human_rejects_out_of_range(mass: float, height: float, name: str) -> None:
    with pytest.raises(ParameterError, match=name):
        Body.human(mass, height)


@given(st.floats(1, 150), st.floats(0.3, 2.5))
def test_human_scales_over_gui_range(mass: float, height: float) -> None:
    b = Body.human(mass, height)
    ref = Body.human(70.0, 1.7)
    assert b.m1 / mass == pytest.approx(ref.m1 / 70.0)
    assert b.h1 / height == pytest.approx(ref.h1 / 1.7)
    assert b.h3 / height == pytest.approx(ref.h3 / 1.7)
    # inertia scales with mass x length^2
    assert b.leg_inertia == pytest.approx(ref.leg_inertia * (mass / 70) * (height / 1.7) ** 2)
