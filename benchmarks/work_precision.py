"""Work-precision figure of the 50 s thesis run from the stored benchmark table.

    python -m benchmarks.work_precision

Reads part (a) of ``benchmarks/results/thesis_speed.csv`` (written by
``python -m benchmarks.thesis_speed``: median wall time and body-trajectory error against
the rtol 1e-6 reference per (rtol, atol)) and draws
``benchmarks/results/thesis_work_precision.png``. The cantilever's figure is drawn by
``python -m benchmarks.cantilever``.
"""

from __future__ import annotations

import csv

from matplotlib.ticker import NullFormatter

from cilia_gym.plotting import subplots

from .common import RESULTS

DEFAULT = ("0.01", "0.01")  # the thesis scene's solver.rtol / solver.atol


def main() -> None:
    rows = [r for r in csv.DictReader(open(RESULTS / "thesis_speed.csv")) if r["part"] == "a" and r["status"] == "ok"]
    figure, axes = subplots(figsize=(6.5, 4.5))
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
    axes.axhline(1e-3, color="0.5", ls=":", lw=1, label="1e-3 of the distance")
    axes.set_xlabel("wall time for 50 s [s] (median of 5, one core)")
    axes.set_ylabel("body position error / distance travelled")
    axes.set_title("Thesis run (Table 4.1), radau, against the rtol 1e-6 reference; labels: rtol / atol", fontsize=9)
    axes.grid(alpha=0.3, which="both")
    axes.legend(fontsize=8, loc="lower left")
    figure.tight_layout()
    figure.savefig(RESULTS / "thesis_work_precision.png", dpi=120)
    print(f"wrote {RESULTS / 'thesis_work_precision.png'}")


if __name__ == "__main__":
    main()
