"""Command line: ``electrovesicle run | ramp | reproduce | sweep | converge | diagram | frequency-scan | presets |
config``."""

from __future__ import annotations

import argparse
import contextlib
import json
import logging
import math
import sys
from pathlib import Path

from .model.config_io import apply_overrides, dump_toml, load_config
from .model.parameters import ConfigError
from .model.presets import PRESET_DESCRIPTIONS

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
    rep = sub.add_parser("reproduce", help="run a figure of the paper and write its comparison table")
    rep.add_argument("target", help="fig3 ... fig12, mesh-study or all")
    rep.add_argument("--out", default=None, help="output folder (default runs/reproduce)")
    rep.add_argument("--quick", action="store_true", help="coarse mesh and 20 s of flow per run (for CI)")
    rep.add_argument("--overwrite", action="store_true", help="empty a non-empty --out folder first")
    rep.add_argument("--resume", action="store_true", help="skip finished targets, continue interrupted ones")
    rep.add_argument("--no-progress", action="store_true", help="no progress bar")
    rep.add_argument(
        "--model",
        choices=("paper", "maxwell"),
        default="paper",
        help="field model of every run (maxwell: the paper's setups under Maxwell-stress forcing)",
    )
    rep.add_argument(
        "--mesh",
        choices=("both", "paper", "converged"),
        default="both",
        help="run each target on the paper's mesh and on the converged adaptive mesh (both), or on one of them",
    )
    rep.add_argument(
        "--workers", type=int, default=None, help="run every column and variant at once on this many local workers"
    )
    rep.add_argument("--scheduler", default=None, metavar="ADDRESS", help="or on an existing Dask scheduler")
    sweep = sub.add_parser("sweep", help="run a grid of runs or ramps on a Dask cluster")
    sweep.add_argument("spec", help="sweep spec FILE.toml (base, mode, [set], [grid], [ramp])")
    sweep.add_argument("--out", default=None, help="sweep folder (default runs/<spec name>)")
    sweep.add_argument("--scheduler", default=None, metavar="ADDRESS", help="existing Dask scheduler, tcp://host:port")
    sweep.add_argument("--workers", type=int, default=None, help="local worker processes (default: the cores)")
    sweep.add_argument("--overwrite", action="store_true", help="empty a non-empty --out folder first")
    sweep.add_argument("--resume", action="store_true", help="continue the sweep in --out; done points are kept")
    sweep.add_argument("--no-progress", action="store_true", help="no progress bar")
    sweep.add_argument("--dry-run", action="store_true", help="validate the spec and list its points; run nothing")
    conv = sub.add_parser("converge", help="the sharp-interface limit: one config at several widths b, on Dask")
    conv.add_argument("config", help="preset name or FILE.toml")
    conv.add_argument(
        "--b", dest="widths", required=True, metavar="LIST", help="interface widths in m, e.g. 1e-6,7.5e-7,5e-7"
    )
    conv.add_argument(
        "--h-per-b",
        type=float,
        default=None,
        metavar="N",
        help="element size b/N at every width (default: the config's b/h)",
    )
    conv.add_argument(
        "--order", type=float, default=2.0, metavar="P", help="order assumed where only two widths have a value"
    )
    conv.add_argument("--set", dest="overrides", action="append", default=[], metavar="SECTION.KEY=VALUE")
    conv.add_argument("--out", default=None, help="study folder (default runs/<config name>-converge)")
    conv.add_argument("--scheduler", default=None, metavar="ADDRESS", help="existing Dask scheduler, tcp://host:port")
    conv.add_argument("--workers", type=int, default=None, help="local worker processes (default: the cores)")
    conv.add_argument("--overwrite", action="store_true", help="empty a non-empty --out folder first")
    conv.add_argument("--resume", action="store_true", help="continue the study in --out; done widths are kept")
    conv.add_argument("--no-progress", action="store_true", help="no progress bar")
    diagram = sub.add_parser("diagram", help="draw the morphology diagram of a sweep folder as PNG")
    diagram.add_argument("folder", help="sweep folder (holds sweep.csv)")
    diagram.add_argument("--x", required=True, help="column on the x axis, e.g. field.E0")
    diagram.add_argument("--y", required=True, help="column on the y axis, e.g. media.sigma_i")
    diagram.add_argument("--out", default=None, help="PNG file (default <folder>/diagram.png)")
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
    from .simulation.run import run

    config = apply_overrides(load_config(args.config), args.overrides)
    out = Path(args.out) if args.out else Path("runs") / Path(args.config).stem
    if args.resume and args.overwrite:
        raise ConfigError("--resume and --overwrite exclude each other")
    result = run(config, out=out, progress=not args.no_progress, overwrite=args.overwrite, resume=args.resume)
    print(json.dumps({k: result.summary[k] for k in ("status", "steps", "time", "bending_energy_J", "shape_class")}))
    print(f"run folder: {out}")
    return 0 if not result.status.startswith("failed") else EXIT_FAILED_RUN


def _cmd_ramp(args: argparse.Namespace) -> int:
    from .studies.ramp import parse_levels, run_ramp

    levels = parse_levels(args.E0)
    config = apply_overrides(load_config(args.config), args.overrides)
    if args.resume and args.overwrite:
        raise ConfigError("--resume and --overwrite exclude each other")
    out = Path(args.out) if args.out else Path("runs") / f"{Path(args.config).stem}-ramp"
    result = run_ramp(config, levels, out, resume=args.resume, overwrite=args.overwrite, progress=not args.no_progress)
    for E0, summary in zip(result.levels, result.summaries, strict=True):
        keys = ("status", "shape_class", "aspect_ratio")
        print(json.dumps({"E0_V_per_m": E0, **{k: summary.get(k) for k in keys}}))
    for E0 in result.not_run:
        print(json.dumps({"E0_V_per_m": E0, "status": "not run"}))
    print(f"ramp folder: {out}")
    return EXIT_FAILED_RUN if result.failed else 0


def _cmd_reproduce(args: argparse.Namespace) -> int:
    from .studies.reproduce import reproduce

    if (args.workers is not None or args.scheduler is not None) and args.verbose < 2:
        import distributed  # Dask logs every worker's start and stop at INFO

        logging.getLogger(distributed.__name__).setLevel(logging.WARNING)

    out = Path(args.out) if args.out else Path("runs") / "reproduce"
    results = reproduce(
        args.target,
        out,
        quick=args.quick,
        overwrite=args.overwrite,
        resume=args.resume,
        progress=not args.no_progress,
        model=args.model,
        mesh=args.mesh,
        scheduler=args.scheduler,
        workers=args.workers,
    )
    for r in results:
        print(json.dumps({"target": r.name, "wall_time_s": round(r.wall_time_s, 1), "failed": r.failed}))
    print(f"reproduction folder: {out}")
    return EXIT_FAILED_RUN if any(r.failed for r in results) else 0


def _cmd_sweep(args: argparse.Namespace) -> int:
    import distributed

    from .studies.sweep import run_sweep
    from .studies.sweep_spec import load_spec

    if args.verbose < 2:  # Dask logs every worker's start and stop at INFO
        logging.getLogger(distributed.__name__).setLevel(logging.WARNING)

    spec = load_spec(args.spec)
    out = Path(args.out) if args.out else Path("runs") / Path(args.spec).stem
    if args.dry_run:
        for point in spec.points:
            print(point.name)
        print(f"{len(spec.points)} points, mode {spec.mode}; would write {out}")
        return 0
    result = run_sweep(
        spec,
        out,
        scheduler=args.scheduler,
        workers=args.workers,
        resume=args.resume,
        overwrite=args.overwrite,
        progress=not args.no_progress,
    )
    for name in result.failed:
        print(json.dumps({"point": name, "status": "failed", "reason": result.outcomes[name].reason}))
    done = len(result.outcomes) - len(result.failed)
    print(f"{done} of {len(result.outcomes)} points finished ({len(result.skipped)} were done already)")
    print(f"sweep folder: {out}")
    return EXIT_FAILED_RUN if result.failed else 0


def _finite(value: float) -> float | None:
    return value if math.isfinite(value) else None


def _cmd_converge(args: argparse.Namespace) -> int:
    import distributed

    from .studies.converge import check_overrides, plan_widths, run_convergence

    if args.verbose < 2:  # Dask logs every worker's start and stop at INFO
        logging.getLogger(distributed.__name__).setLevel(logging.WARNING)
    check_overrides((item.split("=", 1)[0] for item in args.overrides), args.h_per_b)
    config = apply_overrides(load_config(args.config), args.overrides)
    plan = plan_widths(config, args.widths, args.h_per_b, title=args.config)
    out = Path(args.out) if args.out else Path("runs") / f"{Path(args.config).stem}-converge"
    result = run_convergence(
        plan,
        out,
        order=args.order,
        scheduler=args.scheduler,
        workers=args.workers,
        resume=args.resume,
        overwrite=args.overwrite,
        progress=not args.no_progress,
    )
    for b in result.failed:
        print(json.dumps({"b_m": b, "status": "failed", "reason": result.reasons[b]}))
    for key in ("bending_energy_J", "aspect_ratio"):
        with contextlib.suppress(KeyError):
            row = result.table.row(key)
            numbers = {"extrapolated": _finite(row.extrapolated), "order": _finite(row.order)}
            print(json.dumps({"key": key, **numbers, "note": row.note}))
    done = len(result.table.widths) - len(result.failed)
    print(f"{done} of {len(result.table.widths)} widths finished ({len(result.skipped)} were done already)")
    print(f"convergence folder: {out}")
    return EXIT_FAILED_RUN if result.failed else 0


def _cmd_diagram(args: argparse.Namespace) -> int:
    from .studies.diagram import save_diagram

    print(f"diagram: {save_diagram(args.folder, args.x, args.y, args.out)}")
    return 0


def _cmd_frequency_scan(args: argparse.Namespace) -> int:
    from .studies.frequency_scan import parse_frequencies, run_frequency_scan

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
    # -v / -vv raise electrovesicle's own logging; other libraries (matplotlib, h5py) stay at warnings
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s %(name)s: %(message)s")
    logging.getLogger("electrovesicle").setLevel([logging.WARNING, logging.INFO, logging.DEBUG][min(args.verbose, 2)])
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
        if args.command == "reproduce":
            return _cmd_reproduce(args)
        if args.command == "sweep":
            return _cmd_sweep(args)
        if args.command == "converge":
            return _cmd_converge(args)
        if args.command == "diagram":
            return _cmd_diagram(args)
        if args.command == "frequency-scan":
            return _cmd_frequency_scan(args)
        return _cmd_run(args)
    except ConfigError as err:
        print(f"electrovesicle: error: {err}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    sys.exit(main())
