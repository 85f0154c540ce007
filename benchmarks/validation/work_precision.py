"""Work-precision figure of the thesis run from the stored benchmark tables.

    python -m benchmarks.validation.work_precision            # redraw from the stored tables (seconds)
    python -m benchmarks.validation.work_precision --rerun    # re-measure every table first (hours)

Left: the 50 s run with radau at several tolerances, from part (a) of
``benchmarks/results/thesis_speed.csv`` (``python -m benchmarks.perf.thesis_speed``). Right: the
first 5 s with radau, scipy's Radau, BDF and LSODA, from
``benchmarks/results/thesis_methods.csv`` (``python -m benchmarks.validation.thesis_methods``); methods
that did not finish within the budget are listed in the legend, and the explicit RK45 of
``explicit_methods.csv`` is a note (its extrapolated wall time is far off the chart).
Writes ``benchmarks/results/thesis_work_precision.png``.

``--rerun`` first re-measures everything the README's work-precision section shows, with
the commands that made the stored tables: ``benchmarks.perf.thesis_speed`` (first call and the
50 s run at five tolerances, scaling and components), ``benchmarks.validation.thesis_methods`` (scipy and RK45),
``benchmarks.validation.cantilever`` (cantilever work-precision and discretisation, its own figure)
and ``benchmarks.validation.robot_discretisation`` (n = 3 ... 17 against n = 33 over 1 s, its own
figure; the n = 33 run alone takes ~15 min).
"""

from __future__ import annotations

import argparse
import csv
import importlib

from matplotlib.ticker import NullFormatter

from cilia_gym.plotting import subplots

from ..common import RESULTS

DEFAULT = ("0.01", "0.01")  # the thesis scene's solver.rtol / solver.atol
MARKERS = {"radau": "o-", "radau-hysteresis-1e-8": "o:", "scipy-Radau": "s-", "scipy-BDF": "^-", "scipy-LSODA": "v-"}


def read(name: str) -> list[dict]:
    with open(RESULTS / name) as handle:
        return list(csv.DictReader(handle))


def thesis_panel(axes) -> None:
    rows = [r for r in read("thesis_speed.csv") if r["part"] == "a" and r["status"] == "ok"]
    wall = [float(r["median_wall_s"]) for r in rows]
    for key, label, marker in (("body_err_max_rel", "max over output times", "o-"),
                               ("body_err_final_rel", "at t = 50 s", "s--")):
        axes.loglog(wall, [float(r[key]) for r in rows], marker, label=label)
    for r, w in zip(rows, wall):
        text = f"{float(r['rtol']):g} / {float(r['atol']):g}" + (" (default)" if (r["rtol"], r["atol"]) == DEFAULT else "")
        below = (r["rtol"], r["atol"]) in (DEFAULT, ("0.03", "0.01"), ("0.01", "0.001"))  # the cheap points crowd: label some below
        axes.annotate(text, (w, float(r["body_err_max_rel"])), textcoords="offset points",
                      xytext=(6, -12 if below else 6), fontsize=7)
    axes.set_xlim(1.5, 80)
    ticks = [2, 5, 10, 20, 50]
    axes.set_xticks(ticks, [str(t) for t in ticks])
    axes.xaxis.set_minor_formatter(NullFormatter())
    axes.set_xlabel("wall time for 50 s [s]")
    axes.set_title("50 s thesis run, radau; labels: rtol / atol", fontsize=9)


def methods_panel(axes) -> None:
    rows = read("thesis_methods.csv")
    window = None
    for method, marker in MARKERS.items():
        done = [r for r in rows if r["part"] == "a" and r["method"] == method and r["status"] == "ok"]
        failed = [r for r in rows if r["part"] == "a" and r["method"] == method and r["status"] != "ok"]
        if done:
            window = done[0]["t_final"]
            axes.loglog([float(r["median_wall_s"]) for r in done], [float(r["body_err_max_rel"]) for r in done],
                        marker, label=method + (f" ({failed[0]['status']} at rtol {float(failed[0]['rtol']):g})" if failed else ""))
            for r in done:
                below = method == "radau-hysteresis-1e-8"  # coincides with radau at loose tolerances
                axes.annotate(f"{float(r['rtol']):g}/{float(r['atol']):g}",
                              (float(r["median_wall_s"]), float(r["body_err_max_rel"])),
                              textcoords="offset points", xytext=(4, -10 if below else 5), fontsize=6)
        elif failed:
            axes.plot([], [], marker, label=f"{method}: {failed[0]['status']} at rtol {float(failed[0]['rtol']):g}")
    explicit = [r for r in read("explicit_methods.csv") if r["scene"] == "thesis"]
    if explicit and window is not None:  # far off the chart: a note, not a point
        seconds = sorted(float(r["extrapolated_wall_s"]) for r in explicit)[len(explicit) // 2] * float(window) / 50.0
        axes.text(0.02, 0.03, f"explicit RK45: step {float(explicit[0]['mean_step_s']):.2g} s at every rtol "
                  f"(stability),\n~{seconds:.2g} s for these {float(window):g} s (extrapolated), off the chart",
                  transform=axes.transAxes, fontsize=7, color="C3")
    axes.set_xlabel(f"wall time for the first {float(window or 0):g} s [s] (median)")
    axes.set_title("first 5 s: radau vs scipy solve_ivp (same rhs, Jacobian); labels: rtol/atol", fontsize=9)


RERUN = (  # (module, argv) of the stored tables, in the order they are needed
    ("thesis_speed", ["--repeats", "3", "--pairs", "0.1:0.01,0.03:0.01,0.01:0.01,0.01:0.001,0.001:0.0001"]),
    ("thesis_methods", []),
    ("cantilever", ["--repeats", "3"]),
    ("robot_discretisation", ["--t-final", "1", "--rtol", "1e-4"]),
)


def main(argv: list[str] | None = None) -> None:
    parser = argparse.ArgumentParser(prog="python -m benchmarks.validation.work_precision", description=__doc__.split("\n")[0])
    parser.add_argument("--rerun", action="store_true", help="re-measure every table first (hours)")
    if parser.parse_args(argv).rerun:
        for module, module_argv in RERUN:
            importlib.import_module(f"benchmarks.{module}").main(module_argv)
    figure, (left, right) = subplots(1, 2, figsize=(12.0, 4.8))
    thesis_panel(left)
    methods_panel(right)
    for axes in (left, right):
        axes.axhline(1e-3, color="0.5", ls=":", lw=1, label="1e-3 of the distance")
        axes.set_ylabel("body position error / distance travelled")
        axes.grid(alpha=0.3, which="both")
        axes.legend(fontsize=7, loc="upper right" if axes is right else "lower left")
    figure.suptitle("Thesis robot (Table 4.1) against the rtol 1e-6 reference", fontsize=10)
    figure.tight_layout()
    figure.savefig(RESULTS / "thesis_work_precision.png", dpi=120)
    print(f"wrote {RESULTS / 'thesis_work_precision.png'}")


if __name__ == "__main__":
    main()
