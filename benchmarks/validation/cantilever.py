"""Cantilever drop benchmark (scene ``cantilever_gravity``, 2 s, output every 0.01 s).

    .venv/bin/python -m benchmarks.validation.cantilever            # full run (results/cantilever.*)
    .venv/bin/python -m benchmarks.validation.cantilever --quick    # small lists (results/quick/)

(a) Time-integration error vs cost, n = 5 nodes: every method at rtol 1e-2 ... 1e-8
    (atol = 1e-3 rtol); max over output times of |tip - tip_ref| against the stored
    rtol 1e-9 reference (benchmarks/reference/cantilever_gravity_T2_rtol1e-09.npz).
(b) Discretisation error vs cost: radau at rtol 1e-6 (atol 1e-9) for n = 3 ... 33 against
    an n = 33, rtol 1e-8 solution, computed here once and cached in benchmarks/reference/
    (rtol 1e-7 if rtol 1e-8 does not finish within --ref-timeout).
First-call times (numba compilation or cache load) are measured per method in fresh
interpreter processes; all other times are medians of steady-state runs (the solver's own
wall time of the integration, ``result.stats.wall_s``).
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

import numpy as np

from benchmarks.common import (
    announce_machine, apply_defaults,
    REFERENCE, RESULTS, ROOT, command_line, first_call_times, fmt, header, log, markdown_table,
    median_time, run_with_timeout, RunFailed, RunTimeout, solver_stats, write_csv,
)

SCENE = "cantilever_gravity"
T_FINAL = 2.0
DT_OUT = 0.01
METHODS = ("radau", "scipy-Radau", "scipy-BDF", "scipy-LSODA")
BASE_NODES = 5  # part (a); the stored reference has n = 5
BASE_REF_RTOL = 1e-9

# n = 33 is left out: at rtol 1e-6 its 2 s drop takes ~20 min (the error control resolves its
# highest bending modes, ~(n-1)^2 times faster than n = 5's), beyond a benchmark's budget.
FULL = dict(rtols=[1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7], nodes=[3, 5, 9, 17], disc_rtol=1e-6,
            ref_nodes=17, ref_rtols=[1e-7], ref_timeout=900.0, budget=300.0, repeats=5, out=RESULTS)
QUICK = dict(rtols=[1e-2, 1e-4], nodes=[3, 5], disc_rtol=1e-6,
             ref_nodes=9, ref_rtols=[1e-7], ref_timeout=120.0, budget=60.0, repeats=3, out=RESULTS / "quick")


def atol_for(rtol: float) -> float:
    return rtol * 1e-3


def scene_for(nodes: int, extra=()):
    from cilia_gym import build_scene

    return build_scene(SCENE, [f"leg.nodes={nodes}", "solver.max_steps=1000000000", *extra])


def tip_error(tip: np.ndarray, ref_tip: np.ndarray) -> float:
    """max over output times (and legs) of the Euclidean tip-position error [m]."""
    if tip.shape != ref_tip.shape:
        raise ValueError(f"output grids differ: {tip.shape} vs reference {ref_tip.shape}")
    return float(np.max(np.linalg.norm(tip - ref_tip, axis=-1)))


def run_case(scene, method: str, rtol: float, ref_tip: np.ndarray | None) -> dict:
    """One integration; solver statistics and the tip error (runs in a forked child)."""
    from cilia_gym.simulate import simulate

    result = simulate(scene, t_final=T_FINAL, dt_out=DT_OUT, rtol=rtol, atol=atol_for(rtol), method=method)
    row = solver_stats(result)
    if ref_tip is not None:
        row["tip_error"] = tip_error(result.diagnostics()["tip"], ref_tip)
    return row


def warm_up(scene, method: str) -> float:
    """Compile (or load) the kernels of ``method`` in this process; returns compile_s."""
    from cilia_gym.simulate import simulate

    return simulate(scene, t_final=DT_OUT, dt_out=DT_OUT, rtol=1e-4, atol=1e-7, method=method).compile_s


def time_case(scene, method: str, rtol: float, ref_tip, args) -> dict:
    timing = median_time(lambda: run_case(scene, method, rtol, ref_tip), args.repeats,
                         measure=lambda r: r["wall_s"], timeout=args.budget, long_run=args.long_run)
    row = {"method": method, "n": scene.config.leg.nodes, "rtol": rtol, "atol": atol_for(rtol),
           "runs": timing.runs, "status": timing.status if timing.ok else timing.message}
    if timing.result is not None:
        r = timing.result
        row.update(median_wall_s=timing.median, wall_per_sim_s=timing.median / T_FINAL,
                   min_wall_s=min(timing.times), max_wall_s=max(timing.times),
                   steps=r["steps"], rejected=r["rejected"], rhs_evals=r["rhs_evals"], jac_evals=r["jac_evals"],
                   factorizations=r["factorizations"], tip_error=r.get("tip_error"))
    return row


def part_a(args) -> list[dict]:
    from benchmarks.validation.reference import load

    ref = load(SCENE, T_FINAL, BASE_REF_RTOL)
    scene = scene_for(BASE_NODES)
    assert np.allclose(ref["t"], np.linspace(0.0, T_FINAL, len(ref["t"]))), "unexpected reference output grid"
    rows = []
    for method in args.methods:
        log(f"(a) warm-up {method}: first call in this process {warm_up(scene, method):.2f} s")
        for rtol in args.rtols:
            row = time_case(scene, method, rtol, ref["tip"], args)
            row["part"] = "a"
            rows.append(row)
            log(f"(a) {method:12s} rtol {rtol:.0e}: wall {fmt(row.get('median_wall_s'))} s, "
                f"steps {fmt(row.get('steps'))}, rhs {fmt(row.get('rhs_evals'))}, "
                f"tip error {fmt(row.get('tip_error'))} m  [{row['status']}, {row['runs']} runs]")
    return rows


# --------------------------------------------------------------------------- part (b)


def refined_path(nodes: int, rtol: float, directory: Path) -> Path:
    return directory / f"{SCENE}_n{nodes}_T{T_FINAL:g}_rtol{rtol:g}.npz"


def compute_refined(nodes: int, rtol: float) -> dict:
    """Tight-tolerance radau solution at ``nodes`` (same fields as benchmarks/validation/reference.py)."""
    from cilia_gym.simulate import simulate

    scene = scene_for(nodes)
    result = simulate(scene, t_final=T_FINAL, dt_out=DT_OUT, rtol=rtol, atol=atol_for(rtol), method="radau")
    d = result.diagnostics()
    meta = {"scene": SCENE, "t_final": T_FINAL, "rtol": rtol, "atol": atol_for(rtol), "wall_s": result.stats.wall_s,
            "steps": result.stats.steps, "overrides": [f"leg.nodes={nodes}"]}
    return {"t": result.t, "tip": d["tip"], "psi0": d["psi0"], "y_final": result.y[-1], "meta": json.dumps(meta)}


def refined_reference(args) -> tuple[dict, float, str]:
    """Load the cached n = ref_nodes solution, or compute it (tightest rtol that finishes)."""
    directory = REFERENCE if not args.quick else args.out
    for rtol in args.ref_rtols:
        path = refined_path(args.ref_nodes, rtol, directory)
        if path.exists():
            data = np.load(path)
            return {k: data[k] for k in data.files}, rtol, f"loaded from `{path.relative_to(ROOT)}`"
    notes = []
    for i, rtol in enumerate(args.ref_rtols):
        timeout = args.ref_timeout if i + 1 < len(args.ref_rtols) else 3 * args.ref_timeout
        log(f"(b) computing the n = {args.ref_nodes}, rtol {rtol:g} reference (budget {timeout:g} s) ...")
        try:
            data = run_with_timeout(lambda rtol=rtol: compute_refined(args.ref_nodes, rtol), timeout)
        except (RunTimeout, RunFailed) as exc:
            notes.append(f"rtol {rtol:g}: {exc}")
            log(f"(b) reference at rtol {rtol:g}: {exc}")
            continue
        path = refined_path(args.ref_nodes, rtol, directory)
        path.parent.mkdir(parents=True, exist_ok=True)
        np.savez_compressed(path, **data)
        meta = json.loads(str(data["meta"]))
        notes.append(f"computed in {meta['wall_s']:.1f} s ({meta['steps']} steps), cached as "
                     f"`{path.relative_to(ROOT)}`")
        return data, rtol, "; ".join(notes)
    raise RuntimeError("no refined reference could be computed: " + "; ".join(notes))


def part_b(args) -> tuple[list[dict], float, str]:
    ref, ref_rtol, note = refined_reference(args)
    log(f"(b) reference n = {args.ref_nodes}, rtol {ref_rtol:g}: {note}")
    rows = []
    for nodes in args.nodes:
        scene = scene_for(nodes)
        warm_up(scene, "radau")
        row = time_case(scene, "radau", args.disc_rtol, ref["tip"], args)
        row.update(part="b", ref_nodes=args.ref_nodes, ref_rtol=ref_rtol, odes=scene.n_positions)
        rows.append(row)
        log(f"(b) n = {nodes:2d}: wall/sim-s {fmt(row.get('wall_per_sim_s'))} s, steps {fmt(row.get('steps'))}, "
            f"tip error {fmt(row.get('tip_error'))} m  [{row['status']}, {row['runs']} runs]")
    return rows, ref_rtol, note


def first_calls(args) -> list[dict]:
    rows = []
    for method in args.methods:
        for i, r in enumerate(first_call_times(SCENE, [f"leg.nodes={BASE_NODES}"], method=method, processes=2), 1):
            rows.append({"part": "first_call", "method": method, "process": i, **r})
            log(f"first call {method:12s} process {i}: " + (r["error"] if "error" in r else
                f"compile/cache load {r['compile_s']:.2f} s, import {r['import_s']:.2f} s, "
                f"process total {r['process_s']:.2f} s"))
    return rows


# --------------------------------------------------------------------------- output


def plot(rows_a: list[dict], rows_b: list[dict], path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (ax, bx) = plt.subplots(1, 2, figsize=(12, 5))
    for method in dict.fromkeys(r["method"] for r in rows_a):
        pts = [(r["median_wall_s"], r["tip_error"], r["rtol"]) for r in rows_a
               if r["method"] == method and r.get("tip_error") is not None and r["status"] == "ok"]
        if not pts:
            continue
        wall, err, rtol = zip(*pts)
        ax.loglog(wall, err, "o-", label=method)
        for w, e, t in pts:
            ax.annotate(f"{t:.0e}", (w, e), textcoords="offset points", xytext=(4, 4), fontsize=7)
    ax.set_xlabel("median wall time of the 2 s run [s]")
    ax.set_ylabel("max tip error vs rtol 1e-9 reference [m]")
    ax.set_title(f"(a) time-integration error, n = {BASE_NODES} (labels: rtol)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    pts = [(r["wall_per_sim_s"], r["tip_error"], r["n"]) for r in rows_b
           if r.get("tip_error") and r["status"] == "ok" and r["n"] != r["ref_nodes"]]
    if pts:
        wall, err, nodes = zip(*pts)
        bx.loglog(wall, err, "s-", color="C0", label=f"radau rtol {rows_b[0]['rtol']:g}")
        for w, e, n in pts:
            bx.annotate(f"n={n}", (w, e), textcoords="offset points", xytext=(4, 4), fontsize=8)
        bx.legend()
    if rows_b:
        bx.set_title(f"(b) discretisation error vs n = {rows_b[0]['ref_nodes']} (rtol {rows_b[0]['ref_rtol']:g})")
    bx.set_xlabel("wall time per simulated second [s]")
    bx.set_ylabel("max tip error [m]")
    bx.grid(True, which="both", alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


COLUMNS_A = [("method", "method"), ("rtol", "rtol"), ("atol", "atol"), ("median_wall_s", "median wall [s]"),
             ("wall_per_sim_s", "wall / sim s"), ("steps", "steps"), ("rejected", "rejected"),
             ("rhs_evals", "rhs evals"), ("jac_evals", "jac evals"), ("factorizations", "LU"),
             ("tip_error", "max tip error [m]"), ("runs", "runs"), ("status", "status")]
COLUMNS_B = [("n", "n"), ("odes", "ODEs (2nd order)"), ("median_wall_s", "median wall [s]"),
             ("wall_per_sim_s", "wall / sim s"), ("steps", "steps"), ("rhs_evals", "rhs evals"),
             ("tip_error", "max tip error [m]"), ("runs", "runs"), ("status", "status")]
COLUMNS_FIRST = [("method", "method"), ("process", "fresh process"), ("compile_s", "first call [s]"),
                 ("import_s", "import [s]"), ("build_s", "build scene [s]"), ("process_s", "process total [s]"),
                 ("error", "error")]


def write_report(args, info, rows_a, rows_b, ref_rtol, ref_note, rows_first) -> None:
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    lines = header("Cantilever drop benchmark", info, command_line())
    lines += [f"Scene `{SCENE}`, t_final {T_FINAL:g} s, output every {DT_OUT:g} s. Times are medians over "
              f"`runs` runs of the solver's steady-state wall time (`result.stats.wall_s`, kernels already "
              f"compiled); each run had a budget of {args.budget:g} s (runs longer than {args.long_run:g} s stop "
              f"the series after 3 runs). radau's step cap is lifted (`solver.max_steps=1e9`). scipy does not "
              "report accepted/rejected steps (blank).", ""]
    if rows_a:
        lines += [f"## (a) Time-integration error (n = {BASE_NODES}, atol = 1e-3 rtol)", "",
                  f"Error: max over the output times of |tip - tip_ref| against the n = {BASE_NODES}, "
                  f"rtol {BASE_REF_RTOL:g} reference.", ""]
        lines += markdown_table(rows_a, COLUMNS_A) + [""]
    if rows_b:
        lines += [f"## (b) Discretisation error vs cost (radau, rtol {args.disc_rtol:g}, atol {atol_for(args.disc_rtol):g})",
                  "", f"Error: max tip error against n = {args.ref_nodes} at rtol {ref_rtol:g} ({ref_note})."
                  + ("" if ref_rtol == args.ref_rtols[0] else
                     f" **rtol {args.ref_rtols[0]:g} did not finish in {args.ref_timeout:g} s, so rtol "
                     f"{ref_rtol:g} was used.**")
                  + f" The n = {args.ref_nodes} row measures only the time-integration error of rtol "
                  f"{args.disc_rtol:g}.", ""]
        lines += markdown_table(rows_b, COLUMNS_B) + [""]
    if rows_first:
        lines += ["## First call (numba compilation or cache load)", "",
                  f"`python -c` in fresh processes, one after the other: build the n = {BASE_NODES} scene and "
                  "simulate 0.01 s; `first call` is `result.compile_s` (for radau the first `integrate_robot` "
                  "call, for scipy the first `rhs` + `dense_jacobian` calls). The first process compiles if the "
                  "on-disk cache is stale, the second loads the cache.", ""]
        lines += markdown_table(rows_first, COLUMNS_FIRST) + [""]
    lines += [f"Plot: `{(out / 'cantilever_work_precision.png').name}`.", ""]
    (out / "cantilever.md").write_text("\n".join(lines))
    write_csv(rows_a + rows_b + rows_first, out / "cantilever.csv")
    plot(rows_a, rows_b, out / "cantilever_work_precision.png")
    log(f"wrote {out / 'cantilever.md'}, {out / 'cantilever.csv'}, {out / 'cantilever_work_precision.png'}")


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true", help="small lists (rtol 1e-2, 1e-4; n = 3, 5 vs n = 9), "
                   "3 repeats, output in results/quick/")
    p.add_argument("--repeats", type=int, help="timed runs per case (default 5, quick 3)")
    p.add_argument("--budget", type=float, help="wall-clock budget of one run [s] (default 300, quick 60)")
    p.add_argument("--ref-timeout", type=float, help="budget of the rtol 1e-8 refined reference before falling "
                   "back to rtol 1e-7 [s] (default 600, quick 120)")
    p.add_argument("--long-run", type=float, default=60.0, help="runs longer than this [s] stop a series after 3")
    p.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    p.add_argument("--parts", default="a,b,first", help="comma-separated subset of a, b, first")
    args = p.parse_args(argv)
    return apply_defaults(p, args, QUICK, FULL)


def main(argv=None) -> None:
    args = parse_args(argv)
    parts = set(args.parts.split(","))
    info = announce_machine()
    rows_first = first_calls(args) if "first" in parts else []
    rows_a = part_a(args) if "a" in parts else []
    rows_b, ref_rtol, ref_note = part_b(args) if "b" in parts else ([], None, "")
    write_report(args, info, rows_a, rows_b, ref_rtol, ref_note, rows_first)


if __name__ == "__main__":
    main()
