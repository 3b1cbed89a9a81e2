"""A scenario walks at its own speed and timing, the same from the GUI and the CLI
(issue 18: every scenario failed from the command line at the default speed)."""

from __future__ import annotations

import pytest

from app.cli import build_parser, main, settings_from_args
from app.feasible import SCENARIO_MARGIN, feasible, scenario_defaults, scenario_speed
from app.loop import WalkLoop
from app.settings import Settings
from threelp.gait import STEP_LENGTH_LIMIT
from threelp.scenarios import SCENARIOS, scenario

BODIES = [("human", 70.0, 1.7), ("ijrr_adult", 70.0, 1.7), ("ijrr_kid", 30.0, 1.0),
          ("human", 90.0, 1.95)]


@pytest.mark.parametrize("name", SCENARIOS)
def test_the_cli_walks_every_scenario_at_the_speed_the_gui_picks(name):
    cli = settings_from_args(build_parser().parse_args(["export", "--scenario", name]))
    assert cli.scenario == name and feasible(cli)
    loop = WalkLoop(pose=False)
    gui = loop.apply({"scenario": name})
    assert gui.scenario == name
    assert (gui.speed, gui.step_frequency, gui.double_support) == (
        cli.speed, cli.step_frequency, cli.double_support)
    assert not [n for n in loop.notifications if n[0] == "Infeasible setting"]


@pytest.mark.parametrize(("preset", "mass", "height"), BODIES)
def test_the_scenario_speed_is_the_fastest_within_the_margin(preset, mass, height):
    """Oracle: the scenario gait itself (``threelp.scenario``), its step length against
    the margin of the step-length limit, and one slider step faster."""
    base = Settings(preset=preset, mass=mass, height=height, scenario="pseudo_passive")
    v = scenario_speed(base)
    model = base.parameters().model()
    h1 = model.body.h1
    limit = SCENARIO_MARGIN * STEP_LENGTH_LIMIT * h1
    assert 0.0 < v <= 1.0
    assert abs(scenario("pseudo_passive", model, speed=v).step_length) <= limit
    if v < 1.0:  # lowered: one slider step more would pass the margin
        assert abs(scenario("pseudo_passive", model, speed=v + 0.01).step_length) > limit
    assert feasible(scenario_defaults(base))


def test_an_explicit_speed_is_kept_and_an_infeasible_one_names_the_fix(capsys):
    s = settings_from_args(build_parser().parse_args(
        ["export", "--scenario", "stage_walking", "--speed", "0.5"]))
    assert s.speed == 0.5
    assert main(["export", "--scenario", "lip_like", "--speed", "1.0", "--out",
                 "never.bvh", "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "lower the speed to 0.8" in err and "h1" not in err


def test_cli_export_of_a_scenario_writes_the_file(tmp_path):
    out = tmp_path / "walk.bvh"
    assert main(["export", "--scenario", "cop_modulation", "--seconds", "0.3", "--out",
                 str(out), "--quiet"]) == 0
    assert out.read_text().startswith("HIERARCHY")
