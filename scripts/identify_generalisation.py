"""Leave-one-motion-out prediction of the shipped sine tests: does a fit predict a motion it never saw?

For each coil current, the modified Bouc-Wen model is fitted to three of the four motions and predicts
the fourth (NRMSE on the held-out record), with n = 2 and with n free, and so does the same model with a
low-velocity friction branch (``modified_bouc_wen_friction``, n = 2); beside each, each record's own fit
(the model fitted to that record alone: no prediction of it can do better, so it bounds the target from
below). Then one current-dependent model (α, c0, c1 affine in the current; with the friction branch also
its f_s; and with the friction branch those tabulated at the five currents, linear in between) fitted to
three motions at all five currents predicts the fourth motion at every current.

``--per-current`` runs only the current-dependent folds and scores their predictions current by current
(the issue's "≤ 0.10 at every current" asked of one model for all currents).

    .venv/bin/python scripts/identify_generalisation.py --out docs/results/identify_generalisation.md
    .venv/bin/python scripts/identify_generalisation.py --per-current --out docs/results/identify_per_current.md
"""

from __future__ import annotations

import argparse
import datetime
import functools
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np

from mr_suspension_env.identify import fit, fit_current_dependent, load_sine_test, nrmse, shipped_records

MODEL = "modified_bouc_wen"
FRICTION = "modified_bouc_wen_friction"


def motion(name: str) -> str:
    """'25mm0x5Hz1A' → '25mm0x5Hz': the motion of a shipped record, its current dropped."""
    return name.split("Hz")[0] + "Hz"


@functools.cache
def _records() -> tuple:
    """The shipped records, read once per worker process."""
    return tuple(load_sine_test(p) for p in shipped_records())


def _task(spec: tuple) -> tuple:
    """One fit: ("own", model, current, record name, free_n) → its in-sample NRMSE; ("fold", model,
    current, held-out motion, free_n) → (fitted-on mean, predicted); ("dependent", model, None, held-out motion,
    free_n) → (fitted-on mean, predicted mean over the currents, {current: predicted}); a dependent model is
    MODEL, FRICTION, or FRICTION + ":table" (tabulated in the current)."""
    kind, model, current, which, free_n, seed = spec
    records = _records()
    if kind == "own":
        return spec, fit(model, [r for r in records if r.name == which], seed=seed, free_n=free_n).nrmse[0]
    if kind == "fold":
        at = [r for r in records if r.current == current]
        result = fit(model, [r for r in at if motion(r.name) != which], seed=seed, free_n=free_n)
        return spec, (float(np.mean(result.nrmse)), nrmse(result.model, [r for r in at if motion(r.name) == which])[0])
    model, dependence = model.split(":") if ":" in model else (model, "affine")
    cf = fit_current_dependent([r for r in records if motion(r.name) != which], seed=seed, free_n=free_n,
                               friction=model == FRICTION, dependence=dependence)
    held = {float(r.current): nrmse(cf.model_at(r.current), [r])[0] for r in records if motion(r.name) == which}
    return spec, (float(np.mean(list(cf.nrmse.values()))), float(np.mean(list(held.values()))), held)


DEPENDENT = [(MODEL, False), (MODEL, True), (FRICTION, False), (FRICTION + ":table", False)]


def dependent_label(model: str, free_n: bool) -> str:
    form = "tabulated at the five currents" if model.endswith(":table") else "affine"
    return (f"current-dependent ({form}){' + friction' if model.startswith(FRICTION) else ''}, "
            f"{'n free' if free_n else 'n = 2'}")


def per_current(args: argparse.Namespace, motions: list[str], currents: list[float], started: float) -> str:
    """The current-dependent models with n = 2, each fitted to three motions at all currents, their
    prediction of the fourth scored at each current: the table ``--per-current`` writes."""
    models = [(m, f) for m, f in DEPENDENT if not f]
    specs = [("dependent", model, None, m, False, args.seed) for model, _ in models for m in motions]
    with ProcessPoolExecutor(args.workers) as pool:
        done = dict(pool.map(_task, specs))
    lines = ["| model | current (A) | " + " | ".join(f"predicted {m}" for m in motions)
             + " | predicted mean | ≤ 0.10 |", "|---" * (4 + len(motions)) + "|"]
    for model, free_n in models:
        for c in currents:
            held = [done[("dependent", model, None, m, False, args.seed)][2][c] for m in motions]
            mean = float(np.mean(held))
            lines.append(f"| {dependent_label(model, free_n)} | {c:g} | " + " | ".join(f"{h:.3f}" for h in held)
                         + f" | **{mean:.3f}** | {'yes' if mean <= 0.10 else 'no'} |")
    return (f"_Made by `.venv/bin/python scripts/identify_generalisation.py --per-current"
            f"{f' --out {args.out}' if args.out else ''}` on {datetime.date.today().isoformat()} "
            f"({time.perf_counter() - started:.0f} s with {args.workers} workers)._\n\n"
            "Each model fitted to three motions at all five currents, its prediction of the fourth motion "
            "(NRMSE) at each current; the mean is over the four held-out motions at that current.\n\n"
            + "\n".join(lines) + "\n")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, help="Markdown table (default: print only)")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--free-n-currents", type=float, nargs="*", default=[0.0, 1.0],
                    help="currents (A) of the n-free rows (default 0 and 1: each takes ~13 CPU-minutes)")
    ap.add_argument("--workers", type=int, default=2)
    ap.add_argument("--per-current", action="store_true",
                    help="only the current-dependent models (n = 2), their predictions scored at each current")
    args = ap.parse_args()
    started = time.perf_counter()
    records = _records()
    motions = sorted({motion(r.name) for r in records})
    currents = sorted({r.current for r in records})
    text = per_current(args, motions, currents, started) if args.per_current else table(args, records, motions,
                                                                                          currents, started)
    if args.out:
        args.out.write_text(text)
    print(text)


def table(args: argparse.Namespace, records: tuple, motions: list[str], currents: list[float], started: float) -> str:
    """Every row of the main table: per-current fits, own fits and the current-dependent models."""
    rows = ([(MODEL, False, c) for c in currents] + [(MODEL, True, c) for c in currents if c in args.free_n_currents]
            + [(FRICTION, False, c) for c in currents])
    specs = []
    for model, free_n, c in rows:
        specs += [("own", model, c, r.name, free_n, args.seed) for r in records if r.current == c]
        specs += [("fold", model, c, m, free_n, args.seed) for m in motions]
    specs += [("dependent", model, None, m, free_n, args.seed) for model, free_n in DEPENDENT for m in motions]
    with ProcessPoolExecutor(args.workers) as pool:
        done = dict(pool.map(_task, specs))
    print(f"{len(specs)} fits in {time.perf_counter() - started:.0f} s")
    head = ("| model | current (A) | own fit, mean (bound) | fitted on, mean | "
            + " | ".join(f"predicted {m}" for m in motions) + " | predicted mean |")
    lines = [head, "|---" * (5 + len(motions)) + "|"]

    def row(label, current, own, folds):
        cells = " | ".join(f"{p:.3f}" for _, p in folds)
        lines.append(f"| {label} | {current} | {own} | {np.mean([f for f, _ in folds]):.3f} | {cells} | "
                     f"**{np.mean([p for _, p in folds]):.3f}** |")

    for model, free_n, c in rows:
        own = np.mean([done[("own", model, c, r.name, free_n, args.seed)] for r in records if r.current == c])
        row(f"{model}, {'n free' if free_n else 'n = 2'}", f"{c:g}", f"{own:.3f}",
            [done[("fold", model, c, m, free_n, args.seed)] for m in motions])
    for model, free_n in DEPENDENT:
        row(dependent_label(model, free_n), "all", "–",
            [done[("dependent", model, None, m, free_n, args.seed)][:2] for m in motions])
    command = "scripts/identify_generalisation.py" + (f" --out {args.out}" if args.out else "")
    text = (f"_Made by `.venv/bin/python {command}` on {datetime.date.today().isoformat()} "
            f"({time.perf_counter() - started:.0f} s with {args.workers} workers)._\n\n"
            "NRMSE = RMS(model − measured)/RMS(measured). *Own fit*: each record fitted alone (in-sample; no "
            "prediction of that record can beat it). *Fitted on*: the fit's NRMSE on the records it was fitted "
            "to, mean over the four folds. *Predicted*: the NRMSE on the held-out motion (for the "
            "current-dependent model, the mean over its five currents).\n\n" + "\n".join(lines) + "\n")
    return text


if __name__ == "__main__":
    main()
