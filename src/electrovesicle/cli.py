"""Command line: ``electrovesicle run | ramp | frequency-scan | presets | config``."""

from __future__ import annotations

import argparse
import json
import logging
import sys
from pathlib import Path

from .config_io import apply_overrides, dump_toml, load_config
from .parameters import ConfigError
from .presets import PRESET_DESCRIPTIONS

__all__ = ["main"]

EXIT_BAD_INPUT = 2
EXIT_FAILED_RUN = 3


class _Parser(argparse.ArgumentParser):
    """argparse with one-line errors (exit 2, no usage dump)."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"electrovesicle: error: {message}\n")


def _parser() -> argparse.ArgumentParser:
    parser = _Parser(prog="electrovesicle", description="Phase-field vesicles in electric fields.")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="more logging (-vv for every step)")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=_Parser)
    run = sub.add_parser("run", help="simulate a preset or a TOML file to equilibrium")
    run.add_argument("config", help="preset name or FILE.toml")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE")
    run.add_argument("--out", default=None, help="run folder (default runs/<config name>)")
    run.add_argument("--overwrite", action="store_true", help="empty a non-empty --out folder first")
    run.add_argument("--resume", action="store_true", help="continue the run in --out from its last checkpoint")
    run.add_argument("--no-progress", action="store_true", help="no progress bar")
    ramp = sub.add_parser("ramp", help="relax at each field level from the previous level's state")
    ramp.add_argument("config", help="preset name or FILE.toml")
    ramp.add_argument("--E0", required=True, help="START:STOP:STEP in V/m (STOP included), or a list a,b,c")
    ramp.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE")
    ramp.add_argument("--out", default=None, help="ramp folder (default runs/<config name>-ramp)")
    ramp.add_argument("--overwrite", action="store_true", help="empty a non-empty --out folder first")
    ramp.add_argument("--resume", action="store_true", help="continue an interrupted ramp in --out")
    ramp.add_argument("--no-progress", action="store_true", help="no progress bar")
    scan = sub.add_parser("frequency-scan", help="maxwell model: shape class and aspect ratio vs AC frequency")
    scan.add_argument("config", help="preset name or FILE.toml")
    scan.add_argument("--f", dest="frequencies", required=True, help="START:STOP:N in Hz (N points, STOP included)")
    scan.add_argument("--E0", required=True, type=float, help="field amplitude in V/m")
    scan.add_argument("--log", action="store_true", help="geometric frequency spacing")
    scan.add_argument(
        "--method", default="flow", choices=("flow", "static"), help="gradient flow (default) or direct equilibrium"
    )
    scan.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE")
    scan.add_argument("--out", default=None, help="scan folder (default runs/<config name>-frequency-scan)")
    sub.add_parser("presets", help="list the presets")
    cfg = sub.add_parser("config", help="print the resolved TOML of a preset or file")
    cfg.add_argument("config", help="preset name or FILE.toml")
    cfg.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE")
    return parser


def _cmd_run(args: argparse.Namespace) -> int:
    from .api import run

    config = apply_overrides(load_config(args.config), args.overrides)
    out = Path(args.out) if args.out else Path("runs") / Path(args.config).stem
    if args.resume and args.overwrite:
        raise ConfigError("--resume and --overwrite exclude each other")
    result = run(config, out=out, progress=not args.no_progress, overwrite=args.overwrite, resume=args.resume)
    print(json.dumps({k: result.summary[k] for k in ("status", "steps", "time", "bending_energy_J", "shape_class")}))
    print(f"run folder: {out}")
    return 0 if not result.status.startswith("failed") else EXIT_FAILED_RUN


def _cmd_ramp(args: argparse.Namespace) -> int:
    from .ramp import parse_levels, run_ramp

    levels = parse_levels(args.E0)
    config = apply_overrides(load_config(args.config), args.overrides)
    if args.resume and args.overwrite:
        raise ConfigError("--resume and --overwrite exclude each other")
    out = Path(args.out) if args.out else Path("runs") / f"{Path(args.config).stem}-ramp"
    result = run_ramp(config, levels, out, resume=args.resume, overwrite=args.overwrite, progress=not args.no_progress)
    for E0, summary in zip(result.levels, result.summaries, strict=True):
        keys = ("status", "shape_class", "aspect_ratio")
        print(json.dumps({"E0_V_per_m": E0, **{k: summary.get(k) for k in keys}}))
    print(f"ramp folder: {out}")
    failed = len(result.levels) < len(levels) or any(str(s["status"]).startswith("failed") for s in result.summaries)
    return EXIT_FAILED_RUN if failed else 0


def _cmd_frequency_scan(args: argparse.Namespace) -> int:
    from .frequency_scan import parse_frequencies, run_frequency_scan

    frequencies = parse_frequencies(args.frequencies, args.log)
    if not args.E0 >= 0:
        raise ConfigError(f"--E0 {args.E0!r}: allowed [0, inf) V/m")
    config = apply_overrides(load_config(args.config), [*args.overrides, "field.model=maxwell"])
    out = Path(args.out) if args.out else Path("runs") / f"{Path(args.config).stem}-frequency-scan"
    scan = run_frequency_scan(config, frequencies, args.E0, out, method=args.method)
    for row in scan.rows:
        print(json.dumps({k: row[k] for k in ("frequency_Hz", "status", "shape_class", "aspect_ratio")}))
    print(f"scan folder: {out}")
    failed = any(str(row["status"]).startswith("failed") for row in scan.rows)
    return EXIT_FAILED_RUN if failed else 0


def main(argv: list[str] | None = None) -> int:
    """Entry point; returns the exit code (0 ok, 2 bad input, 3 failed run)."""
    parser = _parser()
    try:
        args = parser.parse_args(argv)
    except SystemExit as exc:  # argparse: --help (0) or a one-line usage error (2)
        return int(exc.code or 0)
    logging.basicConfig(
        level=[logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)],
        format="%(levelname)s %(name)s: %(message)s",
    )
    try:
        if args.command == "presets":
            for name, text in PRESET_DESCRIPTIONS.items():
                print(f"{name:12s} {text}")
            return 0
        if args.command == "config":
            print(dump_toml(apply_overrides(load_config(args.config), args.overrides)), end="")
            return 0
        if args.command == "ramp":
            return _cmd_ramp(args)
        if args.command == "frequency-scan":
            return _cmd_frequency_scan(args)
        return _cmd_run(args)
    except ConfigError as err:
        print(f"electrovesicle: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
