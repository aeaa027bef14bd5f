"""The ``mr-suspension`` console script: argument parsing, then a call into the package."""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

from .quarter_car import DAMPER_NAMES, QuarterCar
from .roads import ROAD_TYPES, Road, make_road
from .simulate import SimulationDiverged, SimulationResult, simulate


class CLIError(Exception):
    """A user error the CLI reports in one line, with a non-zero exit."""


def refuse_overwrite(paths: Sequence[Path], force: bool) -> None:
    """Raise :class:`CLIError` naming the first existing path unless ``force`` (nothing is lost silently)."""
    if force:
        return
    for path in paths:
        if path.exists():
            raise CLIError(f"{path} exists; pass --force to overwrite it")


def _add_road_arguments(p: argparse.ArgumentParser, flag: str) -> None:
    p.add_argument(flag, dest="road", choices=sorted(ROAD_TYPES), default="harmonic", help="road type")
    p.add_argument("--amplitude", type=float, default=0.1, help="harmonic: amplitude, m (default 0.1)")
    p.add_argument("--frequency", type=float, default=1.0, help="harmonic: frequency, Hz (default 1)")
    p.add_argument("--height", type=float, default=0.1, help="step: height, m (default 0.1)")
    p.add_argument("--time", type=float, default=0.0, help="step: time of the step, s (default 0)")
    p.add_argument("--class", dest="road_class", default="C", help="iso8608: road class A–H (default C)")
    p.add_argument("--speed", type=float, default=20.0, help="iso8608: vehicle speed, m/s (default 20)")
    p.add_argument("--seed", type=int, default=0, help="iso8608: random seed (default 0)")


def road_from_args(args: argparse.Namespace, duration: float) -> Road:
    """The road the flags describe (only the flags of the chosen type are read)."""
    if args.road == "harmonic":
        return make_road("harmonic", amplitude=args.amplitude, frequency=args.frequency)
    if args.road == "step":
        return make_road("step", height=args.height, time=args.time)
    return make_road("iso8608", road_class=args.road_class, speed=args.speed, duration=duration, seed=args.seed)


def plot_result(result: SimulationResult, path: Path, title: str) -> None:
    """Road, body acceleration, SWS and DTL against time."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    panels = (("x_road", "road (m)"), ("a_body", "body accel. (m/s²)"), ("sws", "SWS (m)"), ("dtl", "DTL (N)"))
    fig, axes = plt.subplots(len(panels), 1, figsize=(8, 8), sharex=True)
    for ax, (key, label) in zip(axes, panels, strict=True):
        ax.plot(result.t, getattr(result, key), lw=1.0)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    axes[0].set_title(title)
    axes[-1].set_xlabel("time (s)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=120)
    plt.close(fig)


def cmd_simulate(args: argparse.Namespace) -> int:
    outputs = [Path(p) for p in (args.out, args.plot) if p]
    refuse_overwrite(outputs, args.force)
    road = road_from_args(args, args.duration)
    car = QuarterCar(damper=args.damper)
    result = simulate(road, car, args.voltage, args.duration, args.dt)
    if args.out:
        result.to_csv(args.out)
    if args.plot:
        volts = f", {args.voltage:g} V" if args.damper == "mr" else ""
        plot_result(result, Path(args.plot), f"{args.road} road, {args.damper} damper{volts}")
    if not outputs:
        peaks = (abs(result.a_body).max(), abs(result.sws).max(), abs(result.dtl).max())
        print(f"peak |a_B| = {peaks[0]:.4g} m/s², peak |SWS| = {peaks[1]:.4g} m, peak |DTL| = {peaks[2]:.4g} N")
    for p in outputs:
        print(f"wrote {p}")
    return 0


def cmd_paper(args: argparse.Namespace) -> int:
    from . import paper

    out = Path(args.out)
    refuse_overwrite([out / "section4_table.csv"], args.force)
    files = paper.reproduce(out, dt=args.dt)
    print(Path(files["table_md"]).read_text(), end="")
    for f in files.values():
        print(f"wrote {f}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="mr-suspension", description="Quarter car with an MR damper.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="simulate the quarter car on one road")
    _add_road_arguments(p, "--road")
    p.add_argument("--damper", choices=DAMPER_NAMES, default="mr")
    p.add_argument("--voltage", type=float, default=0.0, help="constant MR command, V (default 0)")
    p.add_argument("--duration", type=float, default=5.0, help="s (default 5)")
    p.add_argument("--dt", type=float, default=0.001, help="output sampling interval, s (default 0.001)")
    p.add_argument("--out", help="CSV file of the time histories")
    p.add_argument("--plot", help="PNG file of the time histories")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("paper", help="reproduce the paper's section 4 (Figs. 18–20 and a table)")
    p.add_argument("--out", default="out/paper", help="output folder (default out/paper)")
    p.add_argument("--dt", type=float, default=0.001, help="output sampling interval, s")
    p.add_argument("--force", action="store_true", help="overwrite an earlier reproduction in --out")
    p.set_defaults(func=cmd_paper)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except (ValueError, CLIError) as exc:
        print(f"mr-suspension: error: {exc}", file=sys.stderr)
        return 2
    except SimulationDiverged as exc:
        print(f"mr-suspension: simulation failed: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
