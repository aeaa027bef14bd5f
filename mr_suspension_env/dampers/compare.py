"""All damper models on one excitation: loops side by side and a table of loop measures."""

from __future__ import annotations

import csv
from pathlib import Path

from . import MODELS, make_damper
from .loops import Loop, plot_loop, sine_loop

VOLTAGES = (0.0, 1.0, 2.0)  # for the voltage-dependent (Table 1) model


def comparison_loops(amplitude: float = 0.02, frequency: float = 1.0) -> dict[str, Loop]:
    """Every model of the paper at its parameters; the Table 1 model at 0, 1 and 2 V."""
    loops = {}
    for name, cls in MODELS.items():
        if not cls.in_paper:
            continue
        if cls.voltage_dependent:
            for v in VOLTAGES:
                loops[f"{name} {v:g} V"] = sine_loop(make_damper(name), amplitude, frequency, v)
        else:
            loops[name] = sine_loop(make_damper(name), amplitude, frequency)
    return loops


def compare_models(out_dir: str | Path, amplitude: float = 0.02, frequency: float = 1.0) -> dict[str, Path]:
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    loops = comparison_loops(amplitude, frequency)
    big = {k: v for k, v in loops.items() if not MODELS[k.split()[0]].voltage_dependent}
    small = {k: v for k, v in loops.items() if MODELS[k.split()[0]].voltage_dependent}
    exc = f"x = {1e3 * amplitude:g} mm · sin(2π·{frequency:g} Hz·t), last cycle"
    files = {"section2": out / "section2_models.png", "table1": out / "table1_model_voltages.png"}
    plot_loop(big, files["section2"], f"Section 2 models (≈200 kN damper of ref. [8]), {exc}")
    plot_loop(small, files["table1"], f"Modified Bouc-Wen with voltage (Table 1, RD-1005-1), {exc}")
    rows = []
    for name, lp in loops.items():
        top, bottom = lp.force_at_zero_velocity()
        rows.append({"model": name, "energy_per_cycle_J": lp.energy_per_cycle(), "peak_force_N": lp.peak_force(),
                     "force_at_zero_velocity_top_N": top, "force_at_zero_velocity_bottom_N": bottom})
    files["table_csv"], files["table_md"] = out / "model_comparison.csv", out / "model_comparison.md"
    with files["table_csv"].open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    lines = ["| model | energy per cycle (J) | peak force (kN) | force at v = 0, x = +A (kN) | at x = −A (kN) |",
             "|---|---|---|---|---|"]
    for r in rows:
        top, bottom = 1e-3 * r["force_at_zero_velocity_top_N"], 1e-3 * r["force_at_zero_velocity_bottom_N"]
        lines.append(f"| {r['model']} | {r['energy_per_cycle_J']:.1f} | {1e-3 * r['peak_force_N']:.2f} | "
                     f"{top:.2f} | {bottom:.2f} |")
    files["table_md"].write_text("\n".join(lines) + "\n")
    return files
