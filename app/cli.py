"""walk3lp command line: the web app (default) and batch export.

    walk3lp [serve] [--host 127.0.0.1] [--port 8080] [--fps 60] [settings...]
    walk3lp export --seconds 10 --fps 60 --speed 1.2 [settings...] --out walk.glb
    walk3lp export --route circle --route-size 2 --seconds 20 --out circle.glb

``serve`` starts the viser web app and prints its URL; the settings flags set the initial
slider values.  ``export`` records a clip offline (faster than real time) with a progress
bar on stderr: ``.glb`` (glTF binary: the skinned body, or with ``--segments`` one mesh
per segment), ``.bvh`` (motion capture) or ``.html`` (standalone replay page).  Every value
is validated: a value outside its range, or a combination with no periodic gait, exits
with status 2 and a message naming the parameter and its valid range.  Both commands take
the GUI's steering, ``--turn-rate`` or a ``--route`` (``app.cli_steering``): the export
records the turning walk, the app starts with it.
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

from app.cli_steering import (
    add_steering,
    limit_notes,
    steer_changes,
    steer_from_args,
    steering_help,
)
from app.settings import (
    PRESET_SIZE,
    PRESETS,
    REFERENCE_HEIGHT,
    SCENARIO_CHOICES,
    SPECS,
    Settings,
    validate,
)
from threelp.errors import GaitError, ParameterError, check_range

__all__ = ["build_parser", "main", "settings_from_args"]

EXIT_USAGE = 2
EXIT_INTERRUPTED = 130  # 128 + SIGINT, as shells report Ctrl-C

# CLI flag -> Settings field (same ranges and units as the GUI sliders).
FLAGS = {
    "mass": "mass", "height": "height", "speed": "speed",
    "step-frequency": "step_frequency", "double-support": "double_support",
    "step-width": "step_width", "clearance": "clearance", "slope": "slope", "drag": "drag",
    "torso-angle": "torso_angle", "gravity": "gravity", "input-cost": "input_cost",
}


def _range(name: str) -> str:
    """The range of ``SPECS[name]`` as the help texts show it."""
    s = SPECS[name]
    rng = f"{s.low:g}..{s.high:g}"
    return f"{rng} x sqrt({REFERENCE_HEIGHT:g} m / height)" if name == "step_frequency" else rng


def _settings_help() -> str:
    lines = ["settings (same ranges as the GUI sliders):"]
    for flag, name in FLAGS.items():
        s = SPECS[name]
        rng = _range(name)
        lines.append(f"  --{flag:<16} {s.help} [{s.unit}], {rng}, default {s.default:g}")
    lines.append(f"  --preset           body preset: {', '.join(PRESETS)} (default human)")
    lines.append(f"  --scenario         gait: {', '.join(SCENARIO_CHOICES)} (default custom)")
    return "\n".join(lines)


def _add_settings(p: argparse.ArgumentParser) -> None:
    g = p.add_argument_group("settings (GUI units; ranges as in the GUI)")
    for flag, name in FLAGS.items():
        s = SPECS[name]
        if name == "step_width":
            extra = " (omit for the natural width)"
        elif name == "step_frequency":
            extra = f" (default {s.default:g} x sqrt({REFERENCE_HEIGHT:g} m / height))"
        else:
            extra = f" (default {s.default:g})"
        rng = _range(name)
        text = "steps per second" if name == "step_frequency" else s.help
        g.add_argument(f"--{flag}", dest=name, type=float, default=None, metavar=s.unit.upper()
                       .replace(" ", "_").replace("%", "PCT").replace("/", "_PER_"),
                       help=f"{text} [{s.unit}], {rng}{extra}".replace("%", "%%"))
    g.add_argument("--preset", choices=PRESETS, default="human",
                   help="body preset: a human scaled to --mass and --height, or the 3LP "
                   "paper's adult / child (IJRR, table 2; fixed size)")
    g.add_argument("--scenario", choices=SCENARIO_CHOICES, default="custom",
                   help="gait: 'custom' (the sliders) or one of the 3LP paper's five "
                   "gait styles (walked at the nearest feasible speed unless --speed)")


def build_parser() -> argparse.ArgumentParser:
    top = argparse.ArgumentParser(
        prog="walk3lp",
        description="Human-like walking from the closed-form 3LP model: a viser web app "
        "(default command 'serve') and batch glTF / HTML export ('export').",
        epilog="commands:\n  serve   start the web app and print its URL (default)\n"
        "  export  record a clip to .glb (glTF binary) or .html (standalone replay)\n"
        "  dataset make a dataset of labelled clips (walk3lp dataset --help)\n\n"
        + _settings_help() + "\n" + steering_help() + "\n\nexamples:\n  walk3lp --port 8080\n"
        "  walk3lp export --seconds 10 --fps 60 --speed 1.2 --out walk.glb\n"
        "  walk3lp export --route circle --route-size 2 --seconds 20 --out circle.glb\n\n"
        "Run 'walk3lp serve --help' or 'walk3lp export --help' for every flag.  Invalid "
        "values exit with status 2 and name the parameter and its range.",
        formatter_class=argparse.RawDescriptionHelpFormatter)
    sub = top.add_subparsers(dest="command", metavar="{serve,export,dataset}")
    serve = sub.add_parser("serve", help="start the web app (default)",
                           description="Start the walk3lp web app (viser) and print its URL.")
    serve.add_argument("--host", default="127.0.0.1", help="address to bind (127.0.0.1)")
    serve.add_argument("--port", type=int, default=8080,
                       help="port, 0..65535 (8080; the next free one if taken; 0: any)")
    fps = SPECS["fps"]
    serve.add_argument("--fps", type=float, default=fps.default,
                       help=f"display rate, {fps.low:g}..{fps.high:g} ({fps.default:g})")
    serve.add_argument("--segments", action="store_true",
                       help="draw the walker as rigid segments instead of the skinned body "
                       "(half the messages per frame: for many clients or a slow machine)")
    _add_settings(serve)
    add_steering(serve)
    export = sub.add_parser(
        "export", help="record a clip to .glb, .bvh or .html",
        description="Record a walk offline and write it as a glTF binary (.glb: a skinned "
        "body on a humanoid rig), a BVH motion file (.bvh) or a standalone HTML replay "
        "(.html), chosen by the --out extension.")
    sec, fps = SPECS["export_seconds"], SPECS["export_fps"]
    export.add_argument("--seconds", type=float, default=sec.default,
                        help=f"clip length, {sec.low:g}..{sec.high:g} s")
    export.add_argument("--fps", type=float, default=fps.default,
                        help=f"frames per second, {fps.low:g}..{fps.high:g}")
    export.add_argument("--out", default="walk.glb", help="output file (.glb, .bvh or .html)")
    export.add_argument("--segments", action="store_true",
                        help=".glb with one rigid mesh per segment instead of the skinned body")
    export.add_argument("--quiet", action="store_true", help="no progress bar")
    _add_settings(export)
    add_steering(export)
    from dataset.cli import register as register_dataset  # the dataset package's command

    dataset = register_dataset(sub)
    top.commands = {"serve": serve, "export": export,  # type: ignore[attr-defined]
                    "dataset": dataset}
    return top


def settings_from_args(args: argparse.Namespace, notes: list[str] | None = None) -> Settings:
    """Validated ``Settings`` from parsed flags (``ParameterError`` / ``GaitError``).

    A scenario walked at a speed the user did not give takes the feasible speed nearest
    the default, as the GUI does (``app.feasible.nearest_feasible``; why: appended to
    ``notes``); values the user gave are never changed (an infeasible one is an error)."""
    values: dict[str, object] = {"preset": args.preset, "scenario": args.scenario}
    for name in FLAGS.values():
        v = getattr(args, name)
        if v is not None:
            values[name] = v
    if values.get("step_width") is not None:
        values["natural_width"] = False
    if args.preset != "human":
        for k in ("mass", "height"):
            if k in values:
                raise ParameterError(k, values[k], reason=f"the {args.preset} preset has a "
                                     "fixed body; use --preset human to set mass and height")
        values["mass"], values["height"] = PRESET_SIZE[args.preset]
    h = float(values.get("height", REFERENCE_HEIGHT))
    if "step_frequency" not in values and math.isfinite(h) and h > 0:
        f = SPECS["step_frequency"].default
        values["step_frequency"] = round(f * math.sqrt(REFERENCE_HEIGHT / h), 3)
    s = Settings(**values).validated()  # type: ignore[arg-type]
    from app.feasible import check, scenario_defaults

    chosen = scenario_defaults(s, values.get("speed"))  # type: ignore[arg-type]
    if notes is not None and s.scenario != "custom" and "speed" not in values:
        notes.append(f"scenario {s.scenario}: its own speed {chosen.speed:g} m/s and "
                     f"{chosen.step_frequency:g} steps/s (--speed sets another)")
    s = chosen
    check(s)
    return s


def _say(command: str, notes: list[str]) -> None:
    for note in notes:
        sys.stderr.write(f"{command}: note: {note}\n")


class _Progress:
    """The export's progress on stderr: a bar redrawn in place on a terminal, plain lines
    every ``LINE_STEP`` % otherwise (a log file gets a few lines, not a hundred ``\\r``)."""

    LINE_STEP = 10

    def __init__(self, quiet: bool, label: str, stream=None) -> None:
        self.quiet, self.label, self.last = quiet, label, -1
        self.stream = stream or sys.stderr
        isatty = getattr(self.stream, "isatty", None)
        self.tty = bool(isatty and isatty())

    def __call__(self, f: float) -> None:
        pct = round(100 * min(max(f, 0.0), 1.0))
        if self.quiet or pct == self.last:
            return
        if not self.tty:
            if self.last >= 0 and pct // self.LINE_STEP <= self.last // self.LINE_STEP:
                return  # a line per LINE_STEP % (and one at 100 %)
            self.last = pct
            self.stream.write(f"{self.label}: {pct:3d}%\n")
            self.stream.flush()
            return
        self.last = pct
        bar = "#" * (pct // 4) + "-" * (25 - pct // 4)
        self.stream.write(f"\r{self.label} [{bar}] {pct:3d}%")
        if pct >= 100:
            self.stream.write("\n")
        self.stream.flush()


def _fail(prog: str, message: str) -> int:
    """One line on stderr, the library's paper symbols put into words
    (``app.words.user_text``, as the GUI's notifications)."""
    from app.words import user_text

    sys.stderr.write(f"{prog}: error: {user_text(message)}\n")
    return EXIT_USAGE


def _describe(err: Exception) -> str:
    if isinstance(err, GaitError) and err.parameter:
        return f"no feasible gait ({err.parameter}): {err}"
    return str(err)


def _export(args: argparse.Namespace) -> int:
    from app.destination import check_destination, write_atomically
    from app.export import check_export, export_bvh, export_glb, export_html

    out = Path(args.out)
    suffix = out.suffix.lower()
    if suffix not in (".glb", ".bvh", ".html"):
        return _fail("walk3lp export", f"--out {args.out!r}: the file must end in .glb, .bvh "
                     "or .html")
    try:
        check_destination(out)  # before any work: a bad path fails in a second
        settings = settings_from_args(args, notes := [])
        steer = steer_from_args(args)
        notes += limit_notes(settings, steer)
        check_export(args.seconds, args.fps)
    except (ParameterError, GaitError) as err:
        return _fail("walk3lp export", _describe(err))
    _say("walk3lp export", notes)
    progress = _Progress(args.quiet, f"recording {args.seconds:g} s at {args.fps:g} fps")
    try:
        if suffix == ".glb":
            data = export_glb(settings, args.seconds, args.fps, progress,
                              skinned=not args.segments, steer=steer)
        elif suffix == ".bvh":
            data = export_bvh(settings, args.seconds, args.fps, progress,
                              steer).encode("ascii")
        else:
            data = export_html(settings, args.seconds, args.fps, progress,
                               steer).encode("utf-8")
        write_atomically(out, data)
    except (ParameterError, GaitError) as err:
        return _fail("walk3lp export", _describe(err))
    except OSError as err:  # the destination changed while recording
        return _fail("walk3lp export", f"--out {args.out!r}: {err.strerror or err}")
    print(f"wrote {out} ({len(data) / 1024:.0f} kB, {args.seconds:g} s at {args.fps:g} fps)")
    return 0


def _serve(args: argparse.Namespace) -> int:
    try:
        check_range("port", args.port, 0, 65535)
        validate("fps", args.fps)
        settings = settings_from_args(args, notes := [])
        steer = steer_from_args(args)
        notes += limit_notes(settings, steer)
    except (ParameterError, GaitError) as err:
        return _fail("walk3lp serve", _describe(err))
    _say("walk3lp serve", notes)
    from app.server import App

    app = App(host=args.host, port=args.port, fps=args.fps, settings=settings, verbose=False,
              skinned=not args.segments)
    if steer is not None:  # the Steer folder's own request: applied at the first frame
        app.requests.steer(**steer_changes(steer))
    if args.port and app.port != args.port:
        print(f"walk3lp: port {args.port} is busy; using {app.port}", flush=True)
    print(f"walk3lp running at {app.url}  (Ctrl+C to stop)", flush=True)
    app.serve_forever()
    return 0


def _parse(argv: list[str]) -> argparse.Namespace:
    """Parse ``argv``; an unknown flag is reported with the usage of its command."""
    parser = build_parser()
    args, extra = parser.parse_known_args(argv)
    if extra:
        command = getattr(args, "command", None) or "serve"
        parser.commands[command].error(f"unrecognized arguments: {' '.join(extra)}")
    return args


def main(argv: list[str] | None = None) -> int:
    """The command line; returns the exit status (2: bad input, 130: interrupted)."""
    argv = list(sys.argv[1:] if argv is None else argv)
    if not argv or (argv[0] not in ("serve", "export", "dataset")
                    and argv[0] not in ("-h", "--help")):
        argv = ["serve", *argv]
    try:
        args = _parse(argv)
        if args.command == "dataset":
            return args.func(args)
        if args.command == "export":
            return _export(args)
        return _serve(args)
    except KeyboardInterrupt:
        sys.stderr.write("walk3lp: interrupted\n")
        return EXIT_INTERRUPTED


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
