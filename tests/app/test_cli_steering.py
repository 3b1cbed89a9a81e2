"""The command line's steering flags (issue 17): ``walk3lp export --route ...`` and
``--turn-rate ...`` record the turning walk in every format, ``--turn-rate 0`` is the
straight walk byte for byte, bad values exit 2 naming the flag and its range, and
``walk3lp serve`` starts the app on the route.

The turn is read back from the files with readers that do not share the exporter's code:
pygltflib for the .glb (the hips' rotation against the angle its translation sweeps round
a circle fitted to it), the BVH reader of the character tests (its own Euler matrices),
and the HTML replay's recorded viser messages (the follow camera's turn)."""

from __future__ import annotations

import base64
import math
import re
from pathlib import Path

import msgspec
import numpy as np
import pytest
import zstandard
from hypothesis import given, settings
from hypothesis import strategies as st

from app.cli import build_parser, main, settings_from_args
from app.cli_steering import ROUTE_CHOICES, limit_notes, steer_from_args, turn_rate_range
from app.export import walker_for
from app.follow import FOLLOW_TIME
from app.settings import SPECS, Settings
from app.steering import ROUTES, Steer
from tests.app.gltf_check import animation_channels
from tests.character.test_bvh import forward_kinematics, parse_bvh
from threelp.errors import ParameterError

ROOT = Path(__file__).resolve().parents[2]


def _status(argv: list[str]) -> int:
    """``main``'s exit status (argparse's usage errors exit through ``SystemExit``)."""
    try:
        return main(argv)
    except SystemExit as stop:
        return int(stop.code)


def _export(tmp_path: Path, name: str, *flags: str) -> Path:
    out = tmp_path / name
    assert _status(["export", "--quiet", *flags, "--out", str(out)]) == 0
    return out


# -- reading the files back ----------------------------------------------------------------
def _horizontal(v: np.ndarray) -> np.ndarray:
    """World (x, y) of glTF / BVH y-up vectors: the files' axes are world (y, z, x)."""
    return np.column_stack([v[:, 2], v[:, 0]])


def _angle(xy: np.ndarray) -> np.ndarray:
    return np.unwrap(np.arctan2(xy[:, 1], xy[:, 0]))


def _rotate(xyzw: np.ndarray, v: np.ndarray) -> np.ndarray:
    """``v`` rotated by each unit quaternion (x, y, z, w)."""
    q, w = xyzw[:, :3], xyzw[:, 3:]
    t = 2.0 * np.cross(q, v)
    return v + w * t + np.cross(q, t)


def _fit_circle(xy: np.ndarray) -> tuple[np.ndarray, float]:
    """Least-squares circle through ``xy`` (Kasa: x^2 + y^2 = 2 a x + 2 b y + c)."""
    A = np.column_stack([2 * xy[:, 0], 2 * xy[:, 1], np.ones(len(xy))])
    (a, b, c), *_ = np.linalg.lstsq(A, (xy ** 2).sum(axis=1), rcond=None)
    return np.array([a, b]), math.sqrt(c + a * a + b * b)


def _camera_yaw(html: str) -> np.ndarray:
    """The follow camera's turn ``psi`` [rad] of every ``/world`` orientation the replay
    recorded (``wxyz = (cos psi/2, 0, 0, -sin psi/2)``, ``app.follow``; none: 0)."""
    data = base64.b64decode(re.search(r'__VISER_EMBED_DATA__="([^"]*)"', html).group(1))
    inner = zstandard.ZstdDecompressor().decompress(
        data[8:], max_output_size=int.from_bytes(data[:8], "little"))
    n = int.from_bytes(inner[:8], "little")
    messages = msgspec.msgpack.decode(inner[8:8 + n])["messages"]
    wxyz = np.array([m["wxyz"] for _, m in messages
                     if m.get("name") == "/world" and m.get("type") == "SetOrientationMessage"])
    if len(wxyz) == 0:  # never turned: the identity
        return np.zeros(1)
    return np.unwrap(-2.0 * np.arctan2(wxyz[:, 3], wxyz[:, 0]))


# -- the exports record the turn -----------------------------------------------------------
@pytest.mark.parametrize("size", [2.0, 3.0])
def test_a_circle_glb_turns_its_hips_by_the_angle_walked_round_the_circle(tmp_path, size):
    seconds = 14.0
    path = _export(tmp_path, "circle.glb", "--route", "circle", "--route-size", f"{size:g}",
                   "--seconds", f"{seconds:g}", "--fps", "20")
    ch = animation_channels(path.read_bytes(), "hips")
    xy = _horizontal(ch["translation"])
    centre, radius = _fit_circle(xy[len(xy) // 2:])  # once the turn has built up
    assert radius == pytest.approx(size, abs=0.1)  # --route-size reached the walk
    swept = _angle(xy - centre)
    # a left circle at 1 m/s: v t / r radians round it, less the first step's build-up
    assert swept[-1] - swept[0] == pytest.approx(seconds / size, rel=0.15)
    # the hips face along the circle: any horizontal axis of theirs turned as far
    yaw = _angle(_horizontal(_rotate(ch["rotation"], np.array([0.0, 0.0, 1.0]))))
    assert yaw[-1] - yaw[0] == pytest.approx(swept[-1] - swept[0], abs=0.2)


def test_a_turning_bvh_turns_its_hips(tmp_path):
    """The BVH of ``--turn-rate 0.5``: the line between the hip joints (forward
    kinematics of the file) turns as the root's path does."""
    seconds, rate = 6.0, 0.5
    text = _export(tmp_path, "turn.bvh", "--turn-rate", f"{rate:g}", "--seconds",
                   f"{seconds:g}", "--fps", "20").read_text()
    joints, ends, frames, _ = parse_bvh(text)
    fk = [forward_kinematics(joints, ends, row) for row in frames]
    across = np.array([p["leftUpperLeg"] - p["rightUpperLeg"] for p in fk])
    facing = _angle(_horizontal(across)) - 0.5 * math.pi  # left of the walker: +90 deg
    hips = _horizontal(np.array([p["hips"] for p in fk]))
    travel = _angle(np.diff(hips[::10], axis=0))  # the direction of travel, per half second
    walked = walker_for(Settings(), Steer(turn_rate=math.degrees(rate)))
    walked.advance(seconds)
    assert facing[-1] - facing[0] == pytest.approx(walked.heading, abs=0.2)
    assert travel[-1] - travel[0] == pytest.approx(walked.heading, abs=0.3)
    assert walked.heading > 0.6 * rate * seconds  # it did turn, left


def test_an_html_replay_turns_its_camera_with_the_walker(tmp_path):
    seconds = 4.0
    turned = _export(tmp_path, "turn.html", "--turn-rate", "0.7", "--seconds",
                     f"{seconds:g}", "--fps", "10").read_text()
    straight = _export(tmp_path, "straight.html", "--seconds", f"{seconds:g}", "--fps",
                       "10").read_text()
    walked = walker_for(Settings(), Steer(turn_rate=math.degrees(0.7)))
    walked.advance(seconds)
    psi = _camera_yaw(turned)
    # the camera follows the heading through its lag (critically damped: it never leads)
    assert walked.heading - 0.7 * FOLLOW_TIME - 0.2 < psi[-1] <= walked.heading + 1e-6
    assert np.all(np.abs(_camera_yaw(straight)) < 1e-9)


@pytest.mark.parametrize("suffix", [".glb", ".bvh"])
def test_turn_rate_zero_is_the_straight_walk(tmp_path, suffix):
    clip = ("--seconds", "2", "--fps", "20")
    plain = _export(tmp_path, "plain" + suffix, *clip).read_bytes()
    zero = _export(tmp_path, "zero" + suffix, "--turn-rate", "0", *clip).read_bytes()
    turned = _export(tmp_path, "turned" + suffix, "--turn-rate", "0.5", *clip).read_bytes()
    assert zero == plain
    assert turned != plain


# -- bad values ----------------------------------------------------------------------------
@pytest.mark.parametrize("flags,words", [
    (("--turn-rate", "3"), ("--turn-rate", "[-1.5708, 1.5708]", "-90..90 deg/s")),
    (("--turn-rate", "-1.6"), ("--turn-rate", "[-1.5708, 1.5708]")),
    (("--turn-rate", "nan"), ("--turn-rate", "finite")),
    (("--route", "circle", "--route-size", "0.5"), ("--route-size", "[1, 10]")),
    (("--route", "square", "--route-size", "inf"), ("--route-size", "finite")),
    (("--route-size", "3"), ("--route-size", "--route", "figure-eight")),
    (("--turn-rate", "0.5", "--route", "circle"), ("--route", "not allowed", "--turn-rate")),
    (("--route", "oval"), ("--route", "circle", "square", "figure-eight")),
    (("--turn-rate", "left"), ("--turn-rate", "invalid float")),
])
@pytest.mark.parametrize("command", ["export", "serve"])
def test_bad_steering_exits_2_naming_the_flag_and_its_range(tmp_path, capsys, flags, words,
                                                            command):
    out = tmp_path / "x.glb"
    argv = [command, *flags] + (["--out", str(out)] if command == "export" else ["--port", "0"])
    assert _status(argv) == 2
    err = capsys.readouterr().err
    for w in words:
        assert w in err, (w, err)
    assert "Traceback" not in err and not out.exists()


def test_the_flag_ranges_are_the_gui_sliders():
    lo, hi = turn_rate_range()
    spec = SPECS["turn_rate"]
    assert lo == pytest.approx(math.radians(spec.low), abs=5e-5)
    assert hi == pytest.approx(math.radians(spec.high), abs=5e-5)
    assert [r.replace("-", "_") for r in ROUTE_CHOICES] == [r for r in ROUTES if r != "free"]
    text = build_parser().commands["export"].format_help()
    assert f"{lo:g}..{hi:g}" in text and "figure-eight" in text and "1..10" in text


def _steer(*flags: str) -> Steer | None:
    return steer_from_args(build_parser().parse_args(["export", *flags]))


@settings(max_examples=60, deadline=None)
@given(st.floats(allow_nan=False, allow_infinity=False, min_value=-4.0, max_value=4.0))
def test_a_turn_rate_is_the_guis_steer_or_refused(rate):
    lo, hi = turn_rate_range()
    if lo <= rate <= hi:
        s = _steer(f"--turn-rate={rate!r}")
        assert s.route == "free"
        assert SPECS["turn_rate"].low <= s.turn_rate <= SPECS["turn_rate"].high
        assert s.rate == pytest.approx(rate, abs=1e-4)  # the walker's command [rad/s]
    else:
        with pytest.raises(ParameterError, match="--turn-rate"):
            _steer(f"--turn-rate={rate!r}")


@settings(max_examples=40, deadline=None)
@given(st.sampled_from(ROUTE_CHOICES), st.floats(min_value=1.0, max_value=10.0))
def test_a_route_is_the_guis_steer(route, size):
    s = _steer("--route", route, "--route-size", repr(size))
    assert s == Steer(route=route.replace("-", "_"), size=size)
    assert _steer("--route", route).size == SPECS["route_size"].default
    assert _steer() is None


# -- the per-step limit --------------------------------------------------------------------
def test_a_turn_over_the_step_limit_is_said_and_walked_at_the_limit(tmp_path, capsys):
    seconds, rate = 8.0, 1.5
    path = _export(tmp_path, "fast.glb", "--turn-rate", f"{rate:g}", "--seconds",
                   f"{seconds:g}", "--fps", "20", "--segments")
    err = capsys.readouterr().err
    w = walker_for(Settings())
    limit, T = w.turn_limit, w.gait.t_stride
    assert rate * T > limit  # the flag asks more than a step can turn
    assert f"at most {math.degrees(limit):.0f} deg a step" in err
    assert f"{limit / T:.2f} rad/s" in err
    # and the clip turns at that rate once the turn has built up (the pelvis, z up)
    ch = animation_channels(path.read_bytes(), "pelvis")
    forward = _rotate(ch["rotation"], np.array([1.0, 0.0, 0.0]))
    yaw = _angle(forward[:, :2])
    half = len(yaw) // 2
    measured = (yaw[-1] - yaw[half]) / (seconds * (len(yaw) - 1 - half) / (len(yaw) - 1))
    assert measured == pytest.approx(limit / T, rel=0.1)


def test_limit_notes_for_routes():
    s = Settings()
    w = walker_for(s)
    tight = w.gait.speed * w.gait.t_stride / w.turn_limit  # the radius a step limit walks
    assert limit_notes(s, None) == []
    assert limit_notes(s, Steer(route="circle", size=max(1.0, 1.05 * tight))) == []
    assert limit_notes(s, Steer(route="square", size=1.0)) == []
    fast = settings_from_args(build_parser().parse_args(["export", "--speed", "1.5"]))
    (note,) = limit_notes(fast, Steer(route="figure_eight", size=1.0))
    assert "--route figure-eight" in note and "radius 1 m" in note


# -- serve and the README ------------------------------------------------------------------
@pytest.mark.parametrize("flags,want", [
    (("--route", "figure-eight", "--route-size", "3"), Steer(route="figure_eight", size=3.0)),
    (("--turn-rate", "0.5"), Steer(turn_rate=math.degrees(0.5))),
])
def test_serve_starts_the_app_steering(monkeypatch, flags, want):
    from app.server import App

    seen = []

    def one_frame(app: App) -> None:  # instead of serving: one frame of the loop, then stop
        try:
            app.loop.step(1.0 / 60.0)
            w = app.loop.walker
            seen.append((app.loop.steering.steer, w.path is not None, w.turn_rate))
        finally:
            app.stop()

    monkeypatch.setattr(App, "serve_forever", one_frame)
    assert main(["serve", "--port", "0", *flags]) == 0
    ((steer, following, rate),) = seen
    assert steer.route == want.route and steer.size == want.size
    assert steer.turn_rate == pytest.approx(want.turn_rate)
    assert following == (want.route != "free")
    assert rate == pytest.approx(want.rate)


def test_the_readme_turning_export_is_a_valid_command():
    lines = re.findall(r"^    \$ (walk3lp export .+)$", (ROOT / "README.md").read_text(),
                       flags=re.M)
    turning = [c for c in lines if "--route" in c or "--turn-rate" in c]
    assert turning
    for cmd in turning:
        args = build_parser().parse_args(cmd.split()[1:])
        assert steer_from_args(args) is not None
        settings_from_args(args)  # the gait exists


def test_the_steering_docs_quote_the_codes_numbers():
    """docs/app.md's steering section states the limits the code has."""
    from app.scene import FOOTPRINTS
    from app.steering import TURN_CLICK
    from threelp.steering import TURN_ACCELERATION, TURN_CHANGE, TURN_STEP, turn_limit

    doc = " ".join((ROOT / "docs" / "app.md").read_text().split())
    lo, hi = turn_rate_range()
    T = 1.0 / SPECS["step_frequency"].default
    g = 9.81
    for text in (f"`TURN_STEP` = {math.degrees(TURN_STEP):g} deg",
                 f"`TURN_ACCELERATION` = {TURN_ACCELERATION:g} g",
                 f"`TURN_CHANGE` = {math.degrees(TURN_CHANGE):g} deg",
                 f"`TURN_CLICK` = {TURN_CLICK:g} deg/s",
                 f"`FOLLOW_TIME / 2` = {FOLLOW_TIME / 2:g} s",
                 f"`FOOTPRINTS` = {FOOTPRINTS}",
                 f"{lo:g}..{hi:g}",
                 f"T = {T:.2f} s a step",
                 f"{turn_limit(1.0, T, g) / T:.2f} rad/s",
                 f"{math.degrees(turn_limit(2.0, T, g)):.1f} deg a step "
                 f"({turn_limit(2.0, T, g) / T:.2f} rad/s) at 2 m/s",
                 f"about {TURN_ACCELERATION * g * T / TURN_STEP:.2f} m/s",
                 f"{1.0 * T / turn_limit(1.0, T, g):.1f} m at 1 m/s"):
        assert text in doc, text
