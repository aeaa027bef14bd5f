"""Leave-one-motion-out prediction of the shipped sine tests: does a fit predict a motion it never saw?

For each coil current, the modified Bouc-Wen model is fitted to three of the four motions and predicts
the fourth (NRMSE on the held-out record), with n = 2 and with n free; beside it, each record's own fit
(the model fitted to that record alone: no prediction of it can do better, so it bounds the target from
below). Then one current-dependent model (α, c0, c1 affine in the current) fitted to three motions at
all five currents predicts the fourth motion at every current.

    .venv/bin/python scripts/identify_generalisation.py --out docs/fit/generalisation.md
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np

from mr_suspension_env.identify import fit, fit_current_dependent, load_sine_test, nrmse, shipped_records

MODEL = "modified_bouc_wen"


def motion(name: str) -> str:
    """'25mm0x5Hz1A' → '25mm0x5Hz': the motion of a shipped record, its current dropped."""
    return name.split("Hz")[0] + "Hz"


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--out", type=Path, help="Markdown table (default: print only)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args()
    started = time.perf_counter()
    records = [load_sine_test(p) for p in shipped_records()]
    motions = sorted({motion(r.name) for r in records})
    currents = sorted({r.current for r in records})
    head = ("| model | current (A) | own fit, mean (bound) | fitted on, mean | "
            + " | ".join(f"predicted {m}" for m in motions) + " | predicted mean |")
    lines = [head, "|---" * (5 + len(motions)) + "|"]

    def row(label, current, own, fitted, predicted):
        cells = " | ".join(f"{predicted[m]:.3f}" for m in motions)
        lines.append(f"| {label} | {current} | {own} | {np.mean(fitted):.3f} | {cells} | "
                     f"**{np.mean(list(predicted.values())):.3f}** |")
        print(lines[-1], f"({time.perf_counter() - started:.0f} s)", flush=True)

    for free_n in (False, True):
        label = f"{MODEL}, " + ("n free" if free_n else "n = 2")
        for current in currents:
            at = [r for r in records if r.current == current]
            own = np.mean([fit(MODEL, [r], seed=args.seed, free_n=free_n).nrmse[0] for r in at])
            fitted, predicted = [], {}
            for m in motions:
                result = fit(MODEL, [r for r in at if motion(r.name) != m], seed=args.seed, free_n=free_n)
                fitted.append(np.mean(result.nrmse))
                predicted[m] = nrmse(result.model, [r for r in at if motion(r.name) == m])[0]
            row(label, f"{current:g}", f"{own:.3f}", fitted, predicted)
    for free_n in (False, True):
        fitted, predicted = [], {}
        for m in motions:
            cf = fit_current_dependent([r for r in records if motion(r.name) != m], seed=args.seed, free_n=free_n)
            fitted.append(np.mean(list(cf.nrmse.values())))
            predicted[m] = float(np.mean([nrmse(cf.model_at(r.current), [r])[0]
                                          for r in records if motion(r.name) == m]))
        row(f"current-dependent (affine), {'n free' if free_n else 'n = 2'}", "all", "–", fitted, predicted)
    text = (f"_Made by `.venv/bin/python scripts/identify_generalisation.py --out {args.out}` "
            f"({time.perf_counter() - started:.0f} s)._\n\n"
            "NRMSE = RMS(model − measured)/RMS(measured). *Own fit*: each record fitted alone (in-sample; no "
            "prediction of that record can beat it). *Fitted on*: the fit's NRMSE on the records it was fitted "
            "to, mean over the four folds. *Predicted*: the NRMSE on the held-out motion (at every current for "
            "the current-dependent model, averaged).\n\n" + "\n".join(lines) + "\n")
    if args.out:
        args.out.write_text(text)
    print(text)


if __name__ == "__main__":
    main()
