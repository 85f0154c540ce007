"""Speed of the thesis run (scene ``thesis``) and how the cost scales.

    .venv/bin/python -m benchmarks.perf.thesis_speed            # full run (results/thesis_speed.*)
    .venv/bin/python -m benchmarks.perf.thesis_speed --quick    # small lists (results/quick/)
    .venv/bin/python -m benchmarks.perf.thesis_speed --rtol 1e-3 --atol 1e-4   # one tolerance throughout

(a) The 50 s thesis run at a list of (rtol, atol) pairs: median steady-state wall time,
    solver statistics and the body-trajectory error against the rtol 1e-6 reference
    (benchmarks/reference/thesis_T50_rtol1e-06.npz): max over the output times of
    |(X_body, Y_body) - ref| divided by the distance travelled in the reference, and the
    same at the final time. First-call (numba compile / cache load) times come from two
    fresh interpreter processes.
(b) Scaling: N = 3 ... 81 legs (metachronal start, 90 degree lag) x n = 3 ... 17 nodes,
    5 s, at one tolerance: wall per step / (N n) is flat if the cost is linear.
(c) Components: the thesis scene (10 s) with a component left out or switched on with no
    effect; wall per step and the cost of one right-hand side show what each one costs.
All times are medians over several runs of the solver's own wall time
(``result.stats.wall_s``) with the kernels already compiled.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from numba import njit

from cilia_gym.system import rhs

from benchmarks.common import (
    announce_machine, apply_defaults,
    RESULTS, command_line, first_call_times, fmt, header, log, markdown_table, median_time,
    solver_stats, write_csv,
)

SCENE = "thesis"
DT_OUT = 0.05
REF_T, REF_RTOL = 50.0, 1e-6
DEFAULT_PAIRS = [(1e-1, 1e-2), (3e-2, 1e-2), (1e-2, 1e-2), (1e-2, 1e-3), (1e-3, 1e-4), (1e-4, 1e-6)]
SCALING_LEGS = [3, 9, 27, 81]
SCALING_NODES = [3, 5, 9, 17]
COMPONENTS = [
    ("thesis (all components)", []),
    ("no body contact", ["contact.body=false"]),
    ("no gravity", ["gravity.g=0"]),
    ("internal shear on, f = 0", ["shear.enabled=true", "shear.density=0"]),
    ("clamped body", ["body.mode=clamped"]),
]

FULL = dict(t_final=50.0, pairs=DEFAULT_PAIRS, legs=SCALING_LEGS, nodes=SCALING_NODES, scale_t=5.0, comp_t=10.0,
            repeats=5, budget=1800.0, out=RESULTS)
QUICK = dict(t_final=2.0, pairs=[(1e-1, 1e-2), (1e-2, 1e-2)], legs=[3, 9], nodes=[3, 5], scale_t=2.0, comp_t=2.0,
             repeats=3, budget=300.0, out=RESULTS / "quick")


NO_STEP_CAP = "solver.max_steps=1000000000"  # the default cap (1e6) is below what tight tolerances need


def make_scene(overrides=()):
    from cilia_gym import build_scene

    return build_scene(SCENE, [NO_STEP_CAP, *overrides])


def warm_up(scene) -> float:
    from cilia_gym.simulate import simulate

    return simulate(scene, t_final=0.01, dt_out=0.01, rtol=1e-2, atol=1e-2, method="radau").compile_s


def run(scene, t_final: float, rtol: float, atol: float, keep_body: bool = False, method: str = "radau") -> dict:
    """One run: solver statistics (+ body trajectory, final state); in a forked child."""
    from cilia_gym.simulate import simulate

    result = simulate(scene, t_final=t_final, dt_out=DT_OUT, rtol=rtol, atol=atol, method=method)
    row = solver_stats(result)
    row["y_final"] = result.y[-1]
    if keep_body:
        row["t"] = result.t
        row["body"] = result.body
    return row


def timed(scene, t_final, rtol, atol, args, *, timeout, keep_body=False, method="radau"):
    return median_time(lambda: run(scene, t_final, rtol, atol, keep_body, method), args.repeats,
                       measure=lambda r: r["wall_s"], timeout=timeout, long_run=args.long_run)


def stats_columns(timing, t_final: float) -> dict:
    """Row entries common to all parts (median wall and the last run's statistics)."""
    row = {"runs": timing.runs, "status": "ok" if timing.ok else timing.message}
    r = timing.result
    if r is not None:
        row.update(median_wall_s=timing.median, wall_per_sim_s=timing.median / t_final,
                   min_wall_s=min(timing.times), max_wall_s=max(timing.times),
                   **{k: r[k] for k in ("steps", "rejected", "rhs_evals", "jac_evals", "factorizations",
                                        "linear_solves", "contact_switches")})
        if r["steps"]:
            row["wall_per_step_us"] = 1e6 * timing.median / r["steps"]
    return row


# --------------------------------------------------------------------------- part (a)


def thesis_reference(t_final: float):
    """The rtol 1e-6 reference restricted to [0, t_final] (the 50 s one, or for a short
    quick run a stored reference of exactly that length); None if there is none."""
    from benchmarks.validation.reference import load, reference_path

    for ref_t in (REF_T, t_final):
        if ref_t >= t_final and reference_path(SCENE, ref_t, REF_RTOL).exists():
            ref = load(SCENE, ref_t, REF_RTOL)
            keep = ref["t"] <= t_final + 1e-9
            return {"t": ref["t"][keep], "body": ref["body"][keep], "meta": ref["meta"],
                    "name": reference_path(SCENE, ref_t, REF_RTOL).name}
    return None


def body_errors(t, body, ref) -> dict:
    """Body-position errors against the reference, absolute [m] and relative to the
    distance travelled in the reference, |Y_ref(T) - Y_ref(0)|."""
    if len(t) != len(ref["t"]) or not np.allclose(t, ref["t"]):
        raise ValueError("output times differ from the reference's")
    err = np.linalg.norm(body[:, :2] - ref["body"][:, :2], axis=1)
    distance = abs(float(ref["body"][-1, 1] - ref["body"][0, 1]))
    return {"ref_distance_m": distance, "body_err_max_m": float(err.max()), "body_err_max_rel": float(err.max()) / distance,
            "body_err_final_m": float(err[-1]), "body_err_final_rel": float(err[-1]) / distance}


def part_a(args) -> tuple[list[dict], str]:
    ref = thesis_reference(args.t_final)
    if ref is None:
        note = (f"**No reference yet** (benchmarks/reference/thesis_T{REF_T:g}_rtol{REF_RTOL:g}.npz is missing): "
                "the error columns are empty.")
        log("NOTICE: " + note.replace("**", ""))
    else:
        note = f"Reference: `{ref['name']}` (rtol {REF_RTOL:g}, {ref['meta'].get('steps')} steps)" + (
            f", restricted to t <= {args.t_final:g} s." if ref["meta"]["t_final"] > args.t_final else ".")
    scene = make_scene()
    warm_up(scene)
    rows = []
    for rtol, atol in args.pairs:
        timing = timed(scene, args.t_final, rtol, atol, args, timeout=args.budget, keep_body=True)
        row = {"part": "a", "t_final": args.t_final, "rtol": rtol, "atol": atol, **stats_columns(timing, args.t_final)}
        if ref is not None and timing.result is not None:
            row.update(body_errors(timing.result["t"], timing.result["body"], ref))
        rows.append(row)
        log(f"(a) rtol {rtol:g} atol {atol:g}: wall {fmt(row.get('median_wall_s'))} s, steps {fmt(row.get('steps'))}, "
            f"rejected {fmt(row.get('rejected'))}, body error / distance {fmt(row.get('body_err_max_rel'))} "
            f"(final {fmt(row.get('body_err_final_rel'))})  [{row['status']}, {row['runs']} runs]")
    return rows, note


def first_calls(args) -> list[dict]:
    rows = []
    for i, r in enumerate(first_call_times(SCENE, method="radau", rtol=args.rtol, atol=args.atol, processes=2), 1):
        rows.append({"part": "first_call", "process": i, **r})
        log(f"first call, fresh process {i}: " + (r["error"] if "error" in r else
            f"compile/cache load {r['compile_s']:.2f} s (import {r['import_s']:.2f} s, process {r['process_s']:.2f} s)"))
    return rows


# --------------------------------------------------------------------------- part (b)


def part_b(args) -> list[dict]:
    rows = []
    too_slow: list[tuple[int, int]] = []  # (N, n) that did not finish in the budget
    for legs in args.legs:
        for nodes in args.nodes:
            row = {"part": "b", "N": legs, "n": nodes, "t_final": args.scale_t, "rtol": args.rtol, "atol": args.atol}
            blocker = next(((N, n) for N, n in too_slow if N <= legs and n <= nodes), None)
            if blocker is not None:
                row.update(runs=0, status=f"skipped (N = {blocker[0]}, n = {blocker[1]} took > {args.scale_budget:g} s)")
                rows.append(row)
                log(f"(b) N = {legs:2d}, n = {nodes:2d}: {row['status']}")
                continue
            scene = make_scene(["robot.initial_state=metachronal", "robot.phase_lag=90", f"robot.legs={legs}",
                                f"leg.nodes={nodes}"])
            warm_up(scene)
            timing = timed(scene, args.scale_t, args.rtol, args.atol, args, timeout=args.scale_budget)
            row.update(odes=scene.n_positions, **stats_columns(timing, args.scale_t))
            if timing.status == "timeout":
                too_slow.append((legs, nodes))
            if row.get("wall_per_step_us") is not None:
                row["wall_per_step_per_Nn_us"] = row["wall_per_step_us"] / (legs * nodes)
            rows.append(row)
            log(f"(b) N = {legs:2d}, n = {nodes:2d}: wall {fmt(row.get('median_wall_s'))} s, steps {fmt(row.get('steps'))}, "
                f"wall/step {fmt(row.get('wall_per_step_us'))} us, /(N n) {fmt(row.get('wall_per_step_per_Nn_us'))} us"
                f"  [{row['status']}, {row['runs']} runs]")
    return rows


# --------------------------------------------------------------------------- part (c)


@njit
def _rhs_loop(model, inputs, y, count):
    acc = 0.0
    for _ in range(count):
        acc += rhs(model, inputs, y)[0]
    return acc


def rhs_cost_us(scene, y, count: int = 2000, repeats: int = 5) -> float:
    """Median cost of one right-hand side at state ``y`` [us], looped inside numba (no
    per-call dispatch overhead)."""
    y = np.ascontiguousarray(y, dtype=float)
    _rhs_loop(scene.model, scene.inputs, y, 1)
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        _rhs_loop(scene.model, scene.inputs, y, count)
        times.append((time.perf_counter() - start) / count * 1e6)
    return float(np.median(times))


def part_c(args) -> list[dict]:
    rows = []
    for label, overrides in COMPONENTS:
        scene = make_scene(overrides)
        warm_up(scene)
        timing = timed(scene, args.comp_t, args.rtol, args.atol, args, timeout=args.budget)
        row = {"part": "c", "variant": label, "overrides": " ".join(overrides), "t_final": args.comp_t,
               "rtol": args.rtol, "atol": args.atol, "odes": scene.n_positions, **stats_columns(timing, args.comp_t)}
        if timing.result is not None:
            row["rhs_us"] = rhs_cost_us(scene, timing.result["y_final"])
            if row.get("rhs_evals"):
                row["wall_per_rhs_us"] = 1e6 * timing.median / row["rhs_evals"]
        rows.append(row)
        log(f"(c) {label:26s}: wall {fmt(row.get('median_wall_s'))} s, steps {fmt(row.get('steps'))}, "
            f"wall/step {fmt(row.get('wall_per_step_us'))} us, rhs {fmt(row.get('rhs_us'))} us  "
            f"[{row['status']}, {row['runs']} runs]")
    return rows


# --------------------------------------------------------------------------- output

STAT_COLUMNS = [("steps", "steps"), ("rejected", "rejected"), ("rhs_evals", "rhs evals"), ("jac_evals", "jac evals"),
                ("factorizations", "LU"), ("contact_switches", "contact switches")]
COLUMNS_A = ([("rtol", "rtol"), ("atol", "atol"), ("median_wall_s", "median wall [s]"),
              ("wall_per_sim_s", "wall / sim s")] + STAT_COLUMNS +
             [("body_err_max_m", "max body error [m]"), ("body_err_max_rel", "max body error / distance"),
              ("body_err_final_rel", "final body error / distance"), ("runs", "runs"), ("status", "status")])
COLUMNS_FIRST = [("process", "fresh process"), ("compile_s", "first call [s]"), ("import_s", "import [s]"),
                 ("build_s", "build scene [s]"), ("process_s", "process total [s]"), ("error", "error")]
COLUMNS_B = [("N", "N"), ("n", "n"), ("odes", "ODEs (2nd order)"), ("median_wall_s", "median wall [s]"),
             ("steps", "steps"), ("wall_per_step_us", "wall / step [us]"),
             ("wall_per_step_per_Nn_us", "wall / step / (N n) [us]"), ("runs", "runs"), ("status", "status")]
COLUMNS_C = [("variant", "variant"), ("overrides", "overrides"), ("odes", "ODEs"), ("median_wall_s", "median wall [s]"),
             ("steps", "steps"), ("rhs_evals", "rhs evals"), ("contact_switches", "contact switches"),
             ("wall_per_step_us", "wall / step [us]"), ("rhs_us", "one rhs [us]"), ("runs", "runs"), ("status", "status")]


def cheapest_pair(rows_a: list[dict], threshold: float = 1e-3) -> list[str]:
    """The fastest tolerance pair whose body error stays within ``threshold`` of the distance."""
    good = [r for r in rows_a if r.get("body_err_max_rel") is not None and r["body_err_max_rel"] <= threshold]
    if not any(r.get("body_err_max_rel") is not None for r in rows_a):
        return []
    if not good:
        return [f"No tolerance pair keeps the max body error within {threshold:g} of the distance travelled."]
    best = min(good, key=lambda r: r["median_wall_s"])
    return [f"Cheapest pair with max body error / distance <= {threshold:g}: rtol {best['rtol']:g}, atol "
            f"{best['atol']:g} ({best['median_wall_s']:.3g} s, error / distance {best['body_err_max_rel']:.2g})."]


def scaling_fit(rows_b: list[dict]) -> list[str]:
    """Least-squares exponent p of wall / step ~ (N n)^p over the finished combinations."""
    pts = [(r["N"] * r["n"], r["wall_per_step_us"]) for r in rows_b if r.get("wall_per_step_us")]
    if len({x for x, _ in pts}) < 2:
        return []
    x, y = np.log([p[0] for p in pts]), np.log([p[1] for p in pts])
    slope = float(np.polyfit(x, y, 1)[0])
    return [f"Fit over {len(pts)} combinations: wall / step ~ (N n)^{slope:.2f} (1 = linear cost)."]


def write_report(args, info, rows_first, rows_a, note_a, rows_b, rows_c) -> None:
    out = args.out
    out.mkdir(parents=True, exist_ok=True)
    lines = header("Thesis run: speed, accuracy and scaling", info, command_line())
    lines += [f"Solver: radau (cilia_gym.radau), output every {DT_OUT:g} s. Times are medians over `runs` runs of "
              "the solver's steady-state wall time (`result.stats.wall_s`, kernels compiled beforehand); a run "
              f"longer than {args.long_run:g} s ends a series after 3 runs. The step cap is lifted "
              f"(`{NO_STEP_CAP}`; the rtol 1e-6 reference needed more than the default 1e6 steps).", ""]
    if rows_first:
        lines += ["## First call (numba compilation or cache load)", "",
                  "`python -c` in two fresh processes, one after the other: build the thesis scene and simulate "
                  "0.01 s; `first call` is `result.compile_s` (first `integrate_robot` call). The first process "
                  "compiles if the on-disk cache is stale; the second one loads the cache.", ""]
        lines += markdown_table(rows_first, COLUMNS_FIRST) + [""]
    if rows_a:
        lines += [f"## (a) Thesis run, {args.t_final:g} s, at several tolerances", "", note_a,
                  "Body error: max over output times of |(X_body, Y_body) - ref|; relative values are divided by "
                  "the distance travelled in the reference, |Y_ref(T) - Y_ref(0)|"
                  + (f" = {rows_a[0]['ref_distance_m']:.4g} m" if rows_a[0].get("ref_distance_m") else "")
                  + f". Budget per run {args.budget:g} s.", ""]
        lines += markdown_table(rows_a, COLUMNS_A) + [""] + cheapest_pair(rows_a) + [""]
    if rows_b:
        lines += [f"## (b) Scaling with legs N and nodes n ({args.scale_t:g} s, rtol {args.rtol:g}, atol {args.atol:g})",
                  "", "`robot.initial_state=metachronal robot.phase_lag=90`; a linear cost gives a constant "
                  f"wall / step / (N n). Combinations whose first run exceeds {args.scale_budget:g} s are stopped, "
                  "and larger ones skipped.", ""]
        lines += markdown_table(rows_b, COLUMNS_B) + [""] + scaling_fit(rows_b) + [""]
    if rows_c:
        lines += [f"## (c) Components ({args.comp_t:g} s, rtol {args.rtol:g}, atol {args.atol:g})", "",
                  "A component left out (or switched on with no effect) should cost nothing. Leaving one out can "
                  "change the dynamics (step count), so compare wall / step; `one rhs` is the median cost of one "
                  "right-hand-side evaluation at the run's final state, looped inside numba.", ""]
        lines += markdown_table(rows_c, COLUMNS_C) + [""]
    (out / "thesis_speed.md").write_text("\n".join(lines))
    write_csv(rows_first + rows_a + rows_b + rows_c, out / "thesis_speed.csv")
    log(f"wrote {out / 'thesis_speed.md'}, {out / 'thesis_speed.csv'}")


def parse_pairs(text: str) -> list[tuple[float, float]]:
    return [tuple(float(x) for x in item.split(":")) for item in text.split(",")]  # type: ignore[misc]


def parse_args(argv=None):
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--quick", action="store_true",
                   help="2 s runs, 2 tolerance pairs, N = 3, 9 x n = 3, 5, 3 repeats; output in results/quick/")
    p.add_argument("--repeats", type=int, help="timed runs per case (default 5, quick 3)")
    p.add_argument("--rtol", type=float, help="tolerance of (b) and (c) (default 1e-2); without --pairs also the only pair of (a)")
    p.add_argument("--atol", type=float, help="absolute tolerance going with --rtol (default 1e-2)")
    p.add_argument("--pairs", type=parse_pairs, help="(a) tolerance pairs 'rtol:atol,rtol:atol,...'")
    p.add_argument("--budget", type=float, help="wall-clock budget of one run in (a), (c) [s] (default 1800)")
    p.add_argument("--scale-budget", type=float, default=120.0, help="budget of one run in (b) [s]")
    p.add_argument("--long-run", type=float, default=60.0, help="runs longer than this [s] end a series after 3")
    p.add_argument("--parts", default="first,a,b,c", help="comma-separated subset of first, a, b, c")
    args = p.parse_args(argv)
    single = args.rtol is not None
    args.rtol = 1e-2 if args.rtol is None else args.rtol
    args.atol = 1e-2 if args.atol is None else args.atol
    if single and args.pairs is None:
        args.pairs = [(args.rtol, args.atol)]
    return apply_defaults(p, args, QUICK, FULL)


def main(argv=None) -> None:
    args = parse_args(argv)
    parts = set(args.parts.split(","))
    info = announce_machine()
    rows_first = first_calls(args) if "first" in parts else []
    rows_a, note_a = part_a(args) if "a" in parts else ([], "")
    rows_b = part_b(args) if "b" in parts else []
    rows_c = part_c(args) if "c" in parts else []
    write_report(args, info, rows_first, rows_a, note_a, rows_b, rows_c)


if __name__ == "__main__":
    main()
