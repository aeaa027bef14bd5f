"""The ``mr-suspension`` console script: argument parsing, then a call into the package."""

from __future__ import annotations

import argparse
import shlex
import sys
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np

from . import plots
from .checks import finite_number
from .outputs import (
    STDOUT,
    check_output_files,
    check_output_folder,
    check_section_free,
    open_output,
    staged_folder,
    stamp,
)
from .params import MRDamperParams
from .quarter_car import DAMPER_NAMES, QuarterCar
from .quarter_car import MODELS as CAR_MODELS
from .roads import ROAD_TYPES, ISO8608Road, Road, make_road
from .simulate import SimulationDiverged, simulate

MAX_SAMPLES = 5e7  # output samples of one command (about 5 GB of channels): beyond it, a message
MAX_RESPONSE_POINTS = 2000


class CLIError(Exception):
    """A user error the CLI reports in one line, with a non-zero exit."""


def _outputs(args: argparse.Namespace, *flags: str, csv: str | None = None) -> list[str]:
    """The output paths the flags give, all checked before anything is written (``csv``: the flag of a
    CSV output, which may be ``-`` for standard output)."""
    given = [(f, getattr(args, f)) for f in flags if getattr(args, f, None)]
    for flag, path in given:
        if path == STDOUT and flag != csv:
            raise CLIError(f"--{flag.replace('_', '-')} -: only the CSV output can go to standard output")
    check_output_files([p for _, p in given], args.force, stdout_ok=csv is not None)
    return [p for _, p in given]


def _report(outputs: Sequence[str]) -> None:
    for p in outputs:  # the CSV on standard output must stay clean: the messages go to stderr then
        print(f"wrote {p}", file=sys.stderr if STDOUT in outputs else sys.stdout)


def _add_road_arguments(p: argparse.ArgumentParser, flag: str) -> None:
    p.add_argument(flag, dest="road", choices=sorted(ROAD_TYPES), default="harmonic", help="road type")
    g = p.add_argument_group("road shape (only the chosen type's flags are read)")
    g.add_argument("--amplitude", type=float, default=0.1, help="harmonic, sweep: amplitude, m (default 0.1)")
    g.add_argument("--frequency", type=float, default=1.0, help="harmonic: frequency, Hz (default 1)")
    g.add_argument("--height", type=float, default=0.1, help="step, bump: height, m (default 0.1)")
    g.add_argument("--time", type=float, default=0.0, help="step: time of the step; bump: time it starts, s")
    g.add_argument("--length", type=float, default=2.0, help="bump: length along the road, m (default 2)")
    g.add_argument("--speed", type=float, default=20.0, help="iso8608, bump: vehicle speed, m/s (default 20)")
    g.add_argument("--f-start", type=float, default=0.5, help="sweep: start frequency, Hz (default 0.5)")
    g.add_argument("--f-end", type=float, default=20.0, help="sweep: end frequency, Hz (default 20)")
    g.add_argument("--sweep", choices=("linear", "log"), default="log", help="sweep: law (default log)")
    g.add_argument("--class", dest="road_class", default="C", help="iso8608: road class A–H (default C)")
    g.add_argument("--gd-n0", type=float, default=None, help="iso8608: explicit G_d(n0), m³ (overrides --class)")
    g.add_argument("--waviness", type=float, default=2.0, help="iso8608: waviness w (default 2)")
    g.add_argument("--seed", type=int, default=0, help="iso8608: random seed (default 0)")


def road_from_args(args: argparse.Namespace, duration: float) -> Road:
    """The road the flags describe (only the flags of the chosen type are read)."""
    kind = args.road
    if kind == "harmonic":
        return make_road(kind, amplitude=args.amplitude, frequency=args.frequency)
    if kind == "step":
        return make_road(kind, height=args.height, time=args.time)
    if kind == "bump":
        return make_road(kind, height=args.height, length=args.length, speed=args.speed, start=args.time)
    if kind == "sweep":
        return make_road(kind, amplitude=args.amplitude, f0=args.f_start, f1=args.f_end, duration=duration,
                         method=args.sweep)
    return make_road(kind, road_class=args.road_class, speed=args.speed, duration=duration, seed=args.seed,
                     gd_n0=args.gd_n0, waviness=args.waviness)


def _samples(duration: float, dt: float, what: str = "--duration") -> int:
    """Output samples of a run, bounded up front (a tiny --dt would allocate terabytes)."""
    n = finite_number(duration, what, positive=True) / finite_number(dt, "--dt", positive=True)
    if n > MAX_SAMPLES:
        raise CLIError(f"{what} {duration!r} at --dt {dt!r} gives {n:.3g} samples; the limit is {MAX_SAMPLES:g}")
    return round(n)


def _voltage(flag_value: float | None, has_input: bool, damper: str) -> float:
    """The command of ``--voltage`` (0 when not given): refused for a damper without a voltage input and
    outside Table 1's range for one with it."""
    if flag_value is None:
        return 0.0
    if not has_input:
        raise CLIError(f"--voltage: the {damper} damper has no voltage input")
    return MRDamperParams().check_voltage(flag_value, "--voltage")


def cmd_simulate(args: argparse.Namespace) -> int:
    outputs = _outputs(args, "out", "plot", csv="out")
    _samples(args.duration, args.dt)
    road = road_from_args(args, args.duration)
    if args.damper_model:
        if args.model != "v0":
            raise CLIError(f"--damper-model runs the paper's car (v0), not --model {args.model}")
        from .dampers import make_damper
        from .dampers.car import simulate_with_damper

        model = make_damper(args.damper_model)
        voltage = _voltage(args.voltage, model.voltage_dependent, args.damper_model)
        result = simulate_with_damper(road, model, voltage=voltage, duration=args.duration, dt=args.dt)
    else:
        voltage = _voltage(args.voltage, args.damper == "mr", args.damper)
        result = simulate(road, QuarterCar.for_model(args.model, damper=args.damper), voltage, args.duration, args.dt)
    if args.out:
        with open_output(args.out) as fh:
            result.write_csv(fh)
    if args.plot:
        damper = args.damper_model or args.damper
        volts = f", {voltage:g} V" if damper in ("mr", "modified_bouc_wen_voltage") else ""
        plots.plot_result(result, Path(args.plot), f"{args.road} road, {damper} damper{volts}")
    if not outputs:
        peaks = (abs(result.a_body).max(), abs(result.sws).max(), abs(result.dtl).max())
        print(f"peak |a_B| = {peaks[0]:.4g} m/s², peak |SWS| = {peaks[1]:.4g} m, peak |DTL| = {peaks[2]:.4g} N")
    _report(outputs)
    return 0


def cmd_road(args: argparse.Namespace) -> int:
    outputs = _outputs(args, "out", "plot", "psd_plot", csv="out")
    if not outputs:
        raise CLIError("nothing to write: give --out FILE.csv, --plot FILE.png or --psd-plot FILE.png")
    if args.psd_plot and args.road != "iso8608":
        raise CLIError("--psd-plot needs --type iso8608")
    n = _samples(args.duration, args.dt)
    duration, dt = args.duration, args.dt
    road = road_from_args(args, duration)
    t = np.arange(n + 1) * dt
    if args.out:
        with open_output(args.out) as fh:
            plots.write_road_csv(road, t, fh)
    if args.plot:
        plots.plot_road(road, t, Path(args.plot))
    if args.psd_plot:
        assert isinstance(road, ISO8608Road)
        plots.plot_road_psd(road, Path(args.psd_plot))
    _report(outputs)
    return 0


def cmd_response(args: argparse.Namespace) -> int:
    from . import response

    outputs = _outputs(args, "out", "csv", csv="csv")
    if not (0 < args.f_min < args.f_max) or args.points < 2:
        raise CLIError(f"need 0 < --f-min < --f-max and --points >= 2, got {args.f_min}, {args.f_max}, {args.points}")
    car = QuarterCar(damper=args.damper)
    voltage = _voltage(args.voltage, car.damper == "mr", car.damper)
    if args.points > MAX_RESPONSE_POINTS:
        raise CLIError(f"--points must be at most {MAX_RESPONSE_POINTS}, got {args.points}")
    freqs = np.geomspace(args.f_min, args.f_max, args.points)
    resp = response.frequency_response(car, voltage, freqs, args.amplitude)
    label = f"{args.damper}" + (f" {voltage:g} V" if args.damper == "mr" else "")
    response.plot_response({label: resp}, Path(args.out), car.vehicle, car.passive.damping)
    if args.csv:
        rows = np.column_stack([resp.frequency, resp.body_acceleration, resp.sws, resp.dtl])
        with open_output(args.csv) as fh:
            np.savetxt(fh, rows, delimiter=",", header="frequency,body_acceleration_gain,sws_gain,dtl_gain",
                       comments="", fmt="%.8g")
    _report(outputs)
    return 0


def _tune_vehicle_baselines(args: argparse.Namespace) -> int:
    """``tune-baselines --env MRHalfCar-v0|MRFullCar-v0``: ``agents.vehicle_bench.tune`` into that task's
    section of configs/vehicle_baselines.yml (the other sections kept)."""
    from agents import vehicle_bench

    out = Path(args.out) if args.out else vehicle_bench.VEHICLE_BASELINES_FILE
    if args.controllers:
        unknown = [n for n in args.controllers if n not in vehicle_bench.TUNED]
        if unknown:
            raise CLIError(f"unknown controller(s) {unknown}; tunable on {args.env}: {', '.join(vehicle_bench.TUNED)}")
    check_section_free(out, lambda data: args.env in data, args.env, args.force)
    result = vehicle_bench.tune(args.env, args.episodes, args.seed, args.controllers or vehicle_bench.TUNED)
    command = "mr-suspension tune-baselines " + " ".join(shlex.quote(a) for a in sys.argv[2:])
    vehicle_bench.write_tuned(args.env, result, args.episodes, args.seed, command, out)
    print(f"wrote {out}")
    return 0


def cmd_tune_baselines(args: argparse.Namespace) -> int:
    from agents import tuning
    from agents.baselines import BASELINES_FILE

    if args.episodes < 1:
        raise CLIError(f"--episodes must be at least 1, got {args.episodes}")
    if args.env is not None:
        return _tune_vehicle_baselines(args)
    out = Path(args.out) if args.out else BASELINES_FILE
    from agents.baselines import tuning_section

    # a new model's section may join the file; an existing one stays without --force
    check_section_free(out, lambda data: tuning_section(data, args.model) is not None, f"MRQuarterCar-{args.model}",
                       args.force)
    names = args.controllers or list(tuning.GRIDS)
    unknown = [n for n in names if n not in tuning.GRIDS]
    if unknown:
        raise CLIError(f"unknown controller(s) {unknown}; tunable: {', '.join(tuning.GRIDS)}")
    results = {}
    for name in names:
        results[name] = tuning.tune_controller(name, args.episodes, args.seed, args.model)
        r = results[name]
        print(f"{name:20s} {r['objective']:10.1f} (0 V: {r['objective_0V']:.1f})  {r['params']}", flush=True)
    tuning.write_baselines(results, out, args.episodes, args.seed, args.model)
    print(f"wrote {out}")
    return 0


def cmd_loops(args: argparse.Namespace) -> int:
    from .dampers import make_damper
    from .dampers.loops import plot_loop, sine_loop

    outputs = _outputs(args, "out", "csv", csv="csv")
    model = make_damper(args.model)
    voltage = _voltage(args.voltage, model.voltage_dependent, args.model)
    loop = sine_loop(model, args.amplitude, args.frequency, voltage, args.cycles)
    volts = f", {voltage:g} V" if model.voltage_dependent else ""
    title = f"{args.model}: x = {1e3 * args.amplitude:g} mm · sin(2π·{args.frequency:g} Hz·t){volts}, last cycle"
    plot_loop({args.model: loop}, args.out, title)
    if args.csv:
        s = loop.last
        with open_output(args.csv) as fh:
            np.savetxt(fh, np.column_stack([loop.t[s], loop.x[s], loop.v[s], loop.force[s]]), delimiter=",",
                       header="t,x,v,force", comments="", fmt="%.9g")
    summary = f"energy per cycle {loop.energy_per_cycle():.4g} J, peak force {loop.peak_force():.4g} N"
    print(summary, file=sys.stderr if STDOUT in outputs else sys.stdout)
    _report(outputs)
    return 0


def cmd_compare_models(args: argparse.Namespace) -> int:
    from .dampers.compare import compare_models

    out = Path(args.out)
    with staged_folder(out, args.force) as tmp:
        files = compare_models(tmp, args.amplitude, args.frequency)
        table = Path(files["table_md"])
        table.write_text(stamp(args.command_line) + table.read_text())
        print(table.read_text(), end="")
    for f in files.values():
        print(f"wrote {out / Path(f).relative_to(tmp)}")
    return 0


def _records(paths: list[str], x_unit: str, force_unit: str):
    from . import identify

    records = []
    for p in paths:
        path = Path(p)
        if not path.exists():
            raise CLIError(f"data file {path} does not exist")
        if path.suffix.lower() == ".csv":
            records.append(identify.load_csv(path, x_unit, force_unit))
        else:
            records.append(identify.load_sine_test(path))
    return records


def cmd_fit(args: argparse.Namespace) -> int:
    import json

    from . import identify

    outputs = _outputs(args, "out", "plot")
    records = _records(args.data, args.x_unit, args.force_unit)
    currents = {r.current for r in records}
    if args.current_dependent:
        if args.model not in ("modified_bouc_wen", "modified_bouc_wen_friction"):
            raise CLIError("--current-dependent fits the modified_bouc_wen model (eqs. 14–16), with or without its "
                           "friction branch (modified_bouc_wen_friction)")
        cf = identify.fit_current_dependent(records, seed=args.seed, free_n=args.free_n, global_stage=args.global_stage,
                                            friction=args.model == "modified_bouc_wen_friction",
                                            dependence=args.dependence or "affine")
        for name, e in cf.nrmse.items():
            print(f"{args.model} (current-dependent, {cf.dependence}) on {name}: NRMSE {e:.4f}")
        print(json.dumps(cf.params, indent=1))
        if args.out:
            Path(args.out).write_text(json.dumps(identify.fit_to_json(cf, data=args.data, seed=args.seed), indent=1))
        _report(outputs)
        return 0
    if args.dependence is not None:
        raise CLIError(f"--dependence {args.dependence}: the current dependence of a --current-dependent fit; "
                       "this fit is at one current")
    if len(currents) > 1:
        ordered = sorted(currents, key=lambda c: (c is None, c or 0.0))
        shown = ", ".join("unknown" if c is None else f"{c:g} A" for c in ordered)
        raise CLIError(f"--data mixes coil currents ({shown}); fit one current at a time, or pass "
                       "--current-dependent (modified_bouc_wen)")
    result = identify.fit(args.model, records, seed=args.seed, free_n=args.free_n, global_stage=args.global_stage)
    for name, e in zip(result.records, result.nrmse, strict=True):
        print(f"{args.model} on {name}: NRMSE {e:.4f}")
    print(json.dumps(result.params, indent=1))
    if args.out:  # every parameter, fixed ones too: make_damper(model, **params) rebuilds the fit exactly
        Path(args.out).write_text(json.dumps(identify.fit_to_json(result, data=args.data, seed=args.seed), indent=1))
    if args.plot:
        identify.plot_fit(result.model, records, args.plot, f"{args.model} fitted (NRMSE {np.mean(result.nrmse):.3f})")
    _report(outputs)
    return 0


def cmd_predict(args: argparse.Namespace) -> int:
    import csv

    from . import identify

    outputs = _outputs(args, "out", "plot", csv="out")
    saved = identify.load_fit(args.params)
    if args.current is not None and not saved.current_dependent:
        raise CLIError(f"--current: {args.params} is a fit at one current; --current is for a current-dependent fit")
    records = _records(args.data, args.x_unit, args.force_unit)
    predictions = [identify.predict(saved, r, args.current) for r in records]
    log = sys.stderr if STDOUT in outputs else sys.stdout
    for p in predictions:
        print(f"{saved.model_name} on {p.record}: NRMSE {p.nrmse:.4f}", file=log)
    print(f"mean NRMSE over {len(predictions)} record(s): {np.mean([p.nrmse for p in predictions]):.4f}", file=log)
    if args.out:
        with open_output(args.out) as fh:
            w = csv.writer(fh)
            w.writerow(("record", "t", "x", "v", "force_measured", "force_predicted"))
            for r, p in zip(records, predictions, strict=True):
                w.writerows((r.name, *(f"{v:.10g}" for v in row))
                            for row in zip(r.t, r.x, r.v, r.force, p.force, strict=True))
    if args.plot:
        if saved.current_dependent:
            raise CLIError("--plot draws a single-current fit; plot a current-dependent fit's records one current "
                           "at a time with --current")
        identify.plot_fit(saved.model(), records, args.plot, f"{saved.model_name} predicting {len(records)} record(s)")
    _report(outputs)
    return 0


def cmd_rank_models(args: argparse.Namespace) -> int:
    from . import identify

    out = Path(args.out)
    check_output_folder(out, args.force)  # before minutes of fitting
    data = Path(args.data)
    if not data.is_dir():
        raise CLIError(f"--data {data} is not a folder")
    records = [identify.load_sine_test(p) for p in sorted(data.glob("*.txt"))]
    if args.current is not None:
        records = [r for r in records if r.current is not None and abs(r.current - args.current) < 1e-9]
    if not records:
        raise CLIError(f"no records in {data}" + (f" at {args.current} A" if args.current is not None else ""))
    ranking = identify.rank_models(records, args.models, seed=args.seed)
    with staged_folder(out, args.force) as tmp:
        text = identify.write_ranking(ranking, records, tmp, stamp(args.command_line))
    print(text, end="")
    print(f"wrote {out / 'ranking.md'} and one overlay plot per model")
    return 0


def cmd_paper(args: argparse.Namespace) -> int:
    from . import paper

    out = Path(args.out)
    _samples(paper.DURATION, args.dt, "the paper's duration")
    mr, unit = None, "V"
    if args.mr_damper:  # a fitted damper: its command is the coil current
        from .identify import mr_damper_params

        mr, unit = MRDamperParams(**mr_damper_params(args.mr_damper)), "A"
    with staged_folder(out, args.force) as tmp:
        files = paper.reproduce(tmp, dt=args.dt, mr=mr, unit=unit, model=args.model)
        print(Path(files["table_md"]).read_text(), end="")
    for f in files.values():
        print(f"wrote {out / Path(f).relative_to(tmp)}")
    return 0


def build_parser() -> argparse.ArgumentParser:
    from .dampers import MODELS

    parser = argparse.ArgumentParser(prog="mr-suspension", description="Quarter car with an MR damper.")
    sub = parser.add_subparsers(dest="command", required=True)

    p = sub.add_parser("simulate", help="simulate the quarter car on one road")
    _add_road_arguments(p, "--road")
    p.add_argument("--damper", choices=DAMPER_NAMES, default="mr")
    p.add_argument("--model", choices=CAR_MODELS, default="v0", help="the car: v0 the paper's (default), v1 with "
                   "tire lift-off and suspension stops (MRQuarterCar-v1's)")
    p.add_argument("--damper-model", choices=list(MODELS), help="any section-2 model instead (solve_ivp path, slower; "
                   "the paper's car)")
    p.add_argument("--voltage", type=float, help="constant MR command, V (default 0; MR dampers only)")
    p.add_argument("--duration", type=float, default=5.0, help="s (default 5)")
    p.add_argument("--dt", type=float, default=0.001, help="output sampling interval, s (default 0.001)")
    p.add_argument("--out", help="CSV file of the time histories")
    p.add_argument("--plot", help="PNG file of the time histories")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.set_defaults(func=cmd_simulate)

    p = sub.add_parser("road", help="write a road profile (CSV t, x_road, v_road) or plot it")
    _add_road_arguments(p, "--type")
    p.add_argument("--duration", type=float, default=10.0, help="s (default 10)")
    p.add_argument("--dt", type=float, default=0.001, help="sampling interval, s (default 0.001)")
    p.add_argument("--out", help="CSV file with columns t, x_road, v_road")
    p.add_argument("--plot", help="PNG of x_road and v_road against time")
    p.add_argument("--psd-plot", help="iso8608: PNG of the profile's spatial PSD (Welch) against the ISO line")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.set_defaults(func=cmd_road)

    p = sub.add_parser("response", help="body-acceleration, SWS and DTL transmissibility from sine excitation")
    p.add_argument("--damper", choices=DAMPER_NAMES, default="passive")
    p.add_argument("--voltage", type=float, help="constant MR command, V (default 0; MR dampers only)")
    p.add_argument("--amplitude", type=float, default=0.01, help="road amplitude, m (default 0.01)")
    p.add_argument("--f-min", type=float, default=0.5, help="Hz (default 0.5)")
    p.add_argument("--f-max", type=float, default=20.0, help="Hz (default 20)")
    p.add_argument("--points", type=int, default=40, help="log-spaced frequencies (default 40)")
    p.add_argument("--out", default="response.png", help="PNG file (default response.png)")
    p.add_argument("--csv", help="CSV file of the gains")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.set_defaults(func=cmd_response)

    p = sub.add_parser("loops", help="force–displacement and force–velocity loops of one damper model")
    p.add_argument("--model", required=True, choices=list(MODELS), help="damper model")
    p.add_argument("--amplitude", type=float, default=0.02, help="displacement amplitude, m (default 0.02)")
    p.add_argument("--frequency", type=float, default=1.0, help="Hz (default 1)")
    p.add_argument("--voltage", type=float, help="for the voltage-dependent model, V (default 0)")
    p.add_argument("--cycles", type=int, default=3, help="cycles from rest; the last is drawn (default 3)")
    p.add_argument("--out", required=True, help="PNG file")
    p.add_argument("--csv", help="CSV of the last cycle (t, x, v, force)")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.set_defaults(func=cmd_loops)

    p = sub.add_parser("compare-models", help="all damper models on one excitation: loops and a table")
    p.add_argument("--out", default="out/models", help="output folder (default out/models)")
    p.add_argument("--amplitude", type=float, default=0.02, help="m (default 0.02)")
    p.add_argument("--frequency", type=float, default=1.0, help="Hz (default 1)")
    p.add_argument("--force", action="store_true", help="overwrite an earlier comparison in --out")
    p.set_defaults(func=cmd_compare_models)

    # train and evaluate belong to the application layer (agents/): listed here, handed their arguments
    # by main(), so the physics package never imports agents just to parse a command line
    for name, what in APPLICATION_COMMANDS.items():
        sub.add_parser(name, help=what, add_help=False)

    from .identify import FITTABLE

    p = sub.add_parser("fit", help="fit a damper model to measured records")
    p.add_argument("--model", required=True, choices=list(FITTABLE))
    p.add_argument("--data", nargs="+", required=True, help="shipped-format .txt files or CSVs (t, x, v, force)")
    p.add_argument("--x-unit", default="m", help="CSV displacement/velocity unit: m, cm or mm (default m)")
    p.add_argument("--force-unit", default="N", help="CSV force unit: N or kN (default N)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--current-dependent", action="store_true",
                   help="modified_bouc_wen (or its friction variant) only: one model across the records' coil "
                   "currents, α, c0, c1 (and f_s) depending on the current as --dependence says")
    p.add_argument("--dependence", choices=["affine", "table"],
                   help="with --current-dependent: c0, c1, α (and f_s) affine in the current (default; eqs. 14–16, "
                   "the form the car's damper takes), or tabulated at the records' currents, linear in between "
                   "(predicts new motions better, refuses currents outside the fitted range)")
    p.add_argument("--free-n", action="store_true", help="fit the Bouc-Wen exponent n too (1–10; default n = 2, "
                   "the car's exact stroke map)")
    p.add_argument("--global", dest="global_stage", action="store_true",
                   help="add a differential-evolution start before the local least squares (slower)")
    p.add_argument("--out", help="JSON of the fit: every parameter (fixed ones too), the data, the version; "
                   "reloads with `predict --params`")
    p.add_argument("--plot", help="PNG overlay of measured and predicted loops")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.set_defaults(func=cmd_fit)

    p = sub.add_parser("predict", help="predict measured records with a saved fit (fit --out), and its NRMSE")
    p.add_argument("--params", required=True, help="fit JSON written by `mr-suspension fit --out`")
    p.add_argument("--data", nargs="+", required=True, help="shipped-format .txt files or CSVs (t, x, v, force)")
    p.add_argument("--current", type=float, help="coil current, A, for a current-dependent fit (default: the "
                   "record's, from its file name)")
    p.add_argument("--x-unit", default="m", help="CSV displacement/velocity unit: m, cm or mm (default m)")
    p.add_argument("--force-unit", default="N", help="CSV force unit: N or kN (default N)")
    p.add_argument("--out", help="CSV of measured and predicted force per sample ('-': standard output)")
    p.add_argument("--plot", help="PNG of measured and predicted loops")
    p.add_argument("--force", action="store_true", help="overwrite existing output files")
    p.set_defaults(func=cmd_predict)

    p = sub.add_parser("rank-models", help="fit every model to the same records and rank them")
    p.add_argument("--data", required=True, help="folder of shipped-format .txt records")
    p.add_argument("--current", type=float, help="only records at this coil current, A")
    p.add_argument("--models", nargs="*", choices=list(FITTABLE), help="subset (default: all fittable)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--force", action="store_true")
    p.set_defaults(func=cmd_rank_models)

    p = sub.add_parser("tune-baselines", help="tune the classic controllers on training roads")
    p.add_argument("--episodes", type=int, default=64, help="training-road episodes per candidate (default 64)")
    p.add_argument("--seed", type=int, default=7, help="seed of the tuning roads (default 7)")
    p.add_argument("--controllers", nargs="*", help="subset to tune (default: all)")
    p.add_argument("--model", choices=CAR_MODELS, default="v0", help="tune on MRQuarterCar-v0 (default) or -v1; "
                   "each has its own section of the file, the others are kept")
    p.add_argument("--env", choices=("MRHalfCar-v0", "MRFullCar-v0"), help="tune on a multi-corner task instead: "
                   "every quarter-car law per corner and modal skyhook, into configs/vehicle_baselines.yml")
    p.add_argument("--out", help="YAML file (default: configs/baselines.yml, the file make_controller reads; with "
                   "--env configs/vehicle_baselines.yml)")
    p.add_argument("--force", action="store_true", help="overwrite an existing file")
    p.set_defaults(func=cmd_tune_baselines)

    p = sub.add_parser("paper", help="reproduce the paper's section 4 (Figs. 18–20 and a table)")
    p.add_argument("--out", default="out/paper", help="output folder (default out/paper)")
    p.add_argument("--dt", type=float, default=0.001, help="output sampling interval, s")
    p.add_argument("--model", choices=CAR_MODELS, default="v0", help="the car: v0 the paper's (default), v1 with "
                   "tire lift-off and suspension stops (the table then adds airborne and on-the-stops times)")
    p.add_argument("--mr-damper", help="'measured' or a current-dependent fit JSON instead of Table 1's damper "
                   "(the cars then run at its lowest and highest current)")
    p.add_argument("--force", action="store_true", help="overwrite an earlier reproduction in --out")
    p.set_defaults(func=cmd_paper)
    return parser


APPLICATION_COMMANDS = {"train": "train PPO or SAC (same as train.py; --help for its flags)",
                        "evaluate": "benchmark baselines and trained agents (as evaluate.py; --help for its flags)",
                        "oracle": "the clairvoyant optimum of one benchmark episode (--help for its flags)"}


def main(argv: Sequence[str] | None = None) -> int:
    argv = list(sys.argv[1:] if argv is None else argv)
    if argv and argv[0] in APPLICATION_COMMANDS:
        if argv[0] == "train":
            from agents.train_cli import main as app_main
        elif argv[0] == "oracle":
            from agents.oracle_cli import main as app_main
        else:
            from agents.evaluate_cli import main as app_main
        return app_main(argv[1:], prog=f"mr-suspension {argv[0]}")
    parser = build_parser()
    args = parser.parse_args(argv)  # argparse's own one-line usage errors exit 2 too
    args.command_line = "mr-suspension " + " ".join(shlex.quote(a) for a in argv)
    func: Callable[[argparse.Namespace], int] = args.func
    try:
        return func(args)
    except (ValueError, CLIError, OverflowError) as exc:
        print(f"mr-suspension: error: {exc}", file=sys.stderr)
        return 2
    except OSError as exc:  # an unwritable or vanished path: the system's reason, in one line
        print(f"mr-suspension: error: {exc.filename or ''}: {exc.strerror or exc}", file=sys.stderr)
        return 2
    except SimulationDiverged as exc:
        print(f"mr-suspension: simulation failed: {exc}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
