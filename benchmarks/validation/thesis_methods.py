"""Other integrators on the thesis run: scipy's implicit methods and an explicit one.

    .venv/bin/python -m benchmarks.validation.thesis_methods [--t-final 5] [--budget 300] [--repeats 3]

(a) ``cilia_gym.radau`` and scipy ``solve_ivp`` Radau, BDF and LSODA with the same numba
    right-hand side and dense Jacobian (``solver.method=scipy-*``) on the first
    ``--t-final`` s of the thesis run (scipy-Radau needs ~6-8 s of wall per simulated
    second, so not the whole 50 s), at the (rtol, atol) pairs of
    ``benchmarks.perf.thesis_speed`` part (a), timed the same way (median steady-state wall
    time, kernels compiled beforehand, a run stopped after ``--budget`` s), with the same
    body error against the rtol 1e-6 reference restricted to [0, t_final]. scipy gets no
    contact events: the contact mode is read from the state at every evaluation, with no
    hysteresis. The reference was computed with a contact hysteresis of 1e-8 m, the
    default is now 1e-5 m (``benchmarks.validation.contact_tolerance``), so radau runs twice: at the
    default, and as ``radau-hysteresis-1e-8`` with the reference's value.
(b) Explicit: scipy RK45 (Dormand-Prince 5(4), ``solver.method=scipy-RK45``) from the
    thesis initial state over ``--explicit-seconds``: its mean accepted step and the cost
    per simulated second give the wall time 50 s would take; the stiffest eigenvalue of
    the Jacobian at the initial state, |lambda|_max, is what limits the step (an explicit
    method is stable only for h |lambda| below ~3). And the whole 2 s cantilever drop,
    whose stiffness RK45 can afford, with its tip error.

Writes ``benchmarks/results/thesis_methods.{md,csv}`` (a) and ``explicit_methods.{md,csv}`` (b); ``python -m benchmarks.validation.work_precision``
draws these rows with the radau rows of ``thesis_speed.csv``.
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from benchmarks.common import RESULTS, announce_machine, command_line, fmt, header, log, markdown_table, write_csv
from benchmarks.perf.thesis_speed import DEFAULT_PAIRS, body_errors, make_scene, stats_columns, thesis_reference, timed

METHODS = ("radau", "radau-hysteresis-1e-8", "scipy-Radau", "scipy-BDF", "scipy-LSODA")
#: radau with the contact hysteresis the reference was computed with (solver.contact_tolerance
#: 1e-8 m instead of the default 1e-5 m): separates integration error from that model change
REFERENCE_HYSTERESIS = ("radau-hysteresis-1e-8", "radau", ["solver.contact_tolerance=1e-8"])
THESIS_SECONDS = 50.0  # the explicit method's cost is extrapolated to the whole thesis run
COLUMNS_A = [("method", "method"), ("rtol", "rtol"), ("atol", "atol"), ("median_wall_s", "median wall [s]"),
             ("rhs_evals", "rhs evals"), ("jac_evals", "jac evals"), ("factorizations", "LU"),
             ("body_err_max_rel", "max body error / distance"), ("body_err_final_rel", "final body error / distance"),
             ("runs", "runs"), ("status", "status")]


def part_a(args) -> list[dict]:
    from cilia_gym.simulate import simulate

    ref = thesis_reference(args.t_final)
    rows = []
    for label in args.methods:
        label, method, overrides = REFERENCE_HYSTERESIS if label == REFERENCE_HYSTERESIS[0] else (label, label, [])
        scene = make_scene(overrides)
        simulate(scene, t_final=0.01, dt_out=0.01, method=method)  # compile in the parent; the timed children fork
        for rtol, atol in args.pairs:
            timing = timed(scene, args.t_final, rtol, atol, args, timeout=args.budget, keep_body=True, method=method)
            row = {"part": "a", "method": label, "t_final": args.t_final, "rtol": rtol, "atol": atol,
                   **stats_columns(timing, args.t_final)}
            if ref is not None and timing.result is not None:
                row.update(body_errors(timing.result["t"], timing.result["body"], ref))
            rows.append(row)
            log(f"(a) {label} rtol {rtol:g} atol {atol:g}: wall {fmt(row.get('median_wall_s'))} s, "
                f"body error / distance {fmt(row.get('body_err_max_rel'))}  [{row['status']}, {row['runs']} runs]")
            if not timing.ok:
                break  # tighter tolerances of this method cost more still
    return rows


def stiffest_eigenvalue(scene) -> float:
    """|lambda|_max of the first-order system's Jacobian at the initial state [1/s]."""
    from cilia_gym.system import dense_jacobian

    return float(np.max(np.abs(np.linalg.eigvals(dense_jacobian(scene.model, scene.inputs, scene.y0)))))


def part_b(args) -> list[dict]:
    """RK45 on the thesis robot over a short window (step size, extrapolated 50 s cost) and
    on the whole 2 s cantilever drop (tip error against its rtol 1e-9 reference)."""
    from scipy.integrate import solve_ivp

    from benchmarks import cantilever
    from benchmarks.validation.reference import load
    from cilia_gym.system import rhs

    scene = make_scene()
    model, inputs, y0 = scene.model, scene.inputs, scene.y0
    rhs(model, inputs, y0)  # compile
    stiffest = stiffest_eigenvalue(scene)
    without_controller = stiffest_eigenvalue(make_scene(["controller.mode=none"]))  # what sets it
    rows = []
    for rtol in args.explicit_rtols:
        start = time.perf_counter()
        sol = solve_ivp(lambda t, y: rhs(model, inputs, y), (0.0, args.explicit_seconds), y0, method="RK45",
                        rtol=rtol, atol=rtol * 1e-3)
        wall = time.perf_counter() - start
        steps = len(sol.t) - 1
        mean_step = args.explicit_seconds / steps
        rows.append({"part": "b", "scene": "thesis", "method": "scipy-RK45", "rtol": rtol, "atol": rtol * 1e-3,
                     "simulated_s": args.explicit_seconds, "status": "ok" if sol.success else sol.message,
                     "steps": steps, "rhs_evals": int(sol.nfev), "wall_s": wall, "mean_step_s": mean_step,
                     "stiffest_eigenvalue": stiffest, "stiffest_without_controller": without_controller,
                     "h_times_lambda": mean_step * stiffest,
                     "extrapolated_wall_s": wall * THESIS_SECONDS / args.explicit_seconds})
        log(f"(b) thesis RK45 rtol {rtol:g}: {steps} steps in {wall:.2f} s over {args.explicit_seconds:g} s, mean step "
            f"{mean_step:.2e} s, h |lambda|max = {mean_step * stiffest:.2f}, {THESIS_SECONDS:g} s would take "
            f"~{rows[-1]['extrapolated_wall_s']:.0f} s")
    drop = cantilever.scene_for(cantilever.BASE_NODES)
    ref_tip = load(cantilever.SCENE, cantilever.T_FINAL, cantilever.BASE_REF_RTOL)["tip"]
    stiffest = stiffest_eigenvalue(drop)
    for rtol in args.explicit_rtols:
        row = cantilever.time_case(drop, "scipy-RK45", rtol, ref_tip, args)
        rows.append({"part": "b", "scene": cantilever.SCENE, "simulated_s": cantilever.T_FINAL,
                     "stiffest_eigenvalue": stiffest, "wall_s": row.get("median_wall_s"),
                     "mean_step_s": cantilever.T_FINAL / (row["rhs_evals"] / 6) if row.get("rhs_evals") else None,
                     **{k: row.get(k) for k in ("method", "rtol", "atol", "rhs_evals", "tip_error", "runs", "status")}})
        if rows[-1]["mean_step_s"]:
            rows[-1]["h_times_lambda"] = rows[-1]["mean_step_s"] * stiffest
        log(f"(b) cantilever RK45 rtol {rtol:g}: wall {fmt(rows[-1]['wall_s'])} s, tip error "
            f"{fmt(rows[-1].get('tip_error'))} m [{rows[-1]['status']}]")
    return rows


COLUMNS_B = [("scene", "scene"), ("rtol", "rtol"), ("atol", "atol"), ("simulated_s", "simulated [s]"),
             ("rhs_evals", "rhs evals"), ("wall_s", "wall [s]"), ("mean_step_s", "mean step [s]"),
             ("stiffest_eigenvalue", "abs(lambda) max [1/s]"),
             ("stiffest_without_controller", "abs(lambda) max without the P-law [1/s]"),
             ("h_times_lambda", "h abs(lambda) max"),
             ("extrapolated_wall_s", "extrapolated wall for 50 s [s]"), ("tip_error", "max tip error [m]"),
             ("status", "status")]


def write_report(args, info, rows_a, rows_b) -> None:
    """Part (a) to ``thesis_methods.{md,csv}``, part (b) to ``explicit_methods.{md,csv}``."""
    RESULTS.mkdir(parents=True, exist_ok=True)
    if rows_a:
        lines = header("Thesis run: radau against scipy's implicit methods", info, command_line())
        lines += [f"## radau and scipy solve_ivp, first {args.t_final:g} s of the thesis run", "",
                  "Same numba rhs and dense Jacobian as radau; error against the rtol 1e-6 reference of "
                  "`benchmarks.perf.thesis_speed`, restricted to the same window, relative to the distance travelled "
                  "in it. A method's tighter tolerances are skipped once one fails or exceeds the "
                  f"{args.budget:g} s budget (a row with an error but no median: the first run finished, a later "
                  "one exceeded the budget). scipy reports no accepted or rejected step counts.", ""]
        (RESULTS / "thesis_methods.md").write_text("\n".join(lines + markdown_table(rows_a, COLUMNS_A) + [""]))
        write_csv(rows_a, RESULTS / "thesis_methods.csv")
        log(f"wrote {RESULTS / 'thesis_methods.md'}")
    if rows_b:
        lines = header("An explicit method (scipy RK45) on the thesis robot and the cantilever", info, command_line())
        lines += [f"Thesis robot: the first {args.explicit_seconds:g} s, extrapolated wall = window wall x 50 s / "
                  "window (the stiffness does not decay: the P-law stays). Cantilever drop (n = 5): the whole 2 s, "
                  "median wall of up to 3 runs, max tip error against the rtol 1e-9 reference; its mean step is "
                  "estimated as 2 s / (rhs evals / 6) (RK45 evaluates 6 times per step). abs(lambda) max: the "
                  "Jacobian's largest eigenvalue modulus at the initial state; RK45 is stable for h abs(lambda) "
                  "up to ~3.3 on the negative real axis.", ""]
        (RESULTS / "explicit_methods.md").write_text("\n".join(lines + markdown_table(rows_b, COLUMNS_B) + [""]))
        write_csv(rows_b, RESULTS / "explicit_methods.csv")
        log(f"wrote {RESULTS / 'explicit_methods.md'}")


def main(argv=None) -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--t-final", type=float, default=5.0)
    p.add_argument("--methods", nargs="+", default=list(METHODS), choices=METHODS)
    p.add_argument("--pairs", type=lambda text: [tuple(float(x) for x in item.split(":")) for item in text.split(",")],
                   default=DEFAULT_PAIRS[2:], help="'rtol:atol,...' (default: thesis_speed's from 1e-2:1e-2)")
    p.add_argument("--budget", type=float, default=300.0, help="wall-clock budget of one run [s]")
    p.add_argument("--repeats", type=int, default=3)
    p.add_argument("--long-run", type=float, default=30.0, help="runs longer than this [s] end a series after one")
    p.add_argument("--explicit-seconds", type=float, default=0.02)
    p.add_argument("--explicit-rtols", type=float, nargs="+", default=[1e-2, 1e-4, 1e-6])
    p.add_argument("--parts", default="a,b")
    args = p.parse_args(argv)
    if args.repeats < 1 or args.budget <= 0 or args.explicit_seconds <= 0:
        p.error("--repeats >= 1, --budget > 0 and --explicit-seconds > 0 expected")
    parts = set(args.parts.split(","))
    info = announce_machine()
    rows_b = part_b(args) if "b" in parts else []
    rows_a = part_a(args) if "a" in parts else []
    write_report(args, info, rows_a, rows_b)


if __name__ == "__main__":
    main()
