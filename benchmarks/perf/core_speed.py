"""The core's cost, measured side by side against an earlier commit (issue: the core at its floor).

    .venv/bin/python -m benchmarks.perf.core_speed [--baseline 9b611e4] [--repeats 3] [--parts thesis,random,kernels,cantilever,scaling]

Every measurement runs in a fresh worker process (this file run as a script) with
``PYTHONPATH`` pointing at the code under test: this checkout ("new") or a git worktree of
``--baseline`` ("old", made under /tmp). Old and new runs alternate, so both see the same
machine; each row gives the median of ``--repeats`` runs and the ratio old / new. Timings are
the solver's own wall time (compiled kernels; the worker compiles or loads them first).

Parts:
  thesis      the 50 s thesis run at its default tolerance: wall, steps, rejected steps by
              cause, Newton iterations, cost per step, and the body error against the rtol 1e-6
              reference (benchmarks/reference/thesis_T50_rtol1e-06.npz).
  random      40 env steps (2 s) of seeded random actions: base moments (+-10 N m), shear
              densities, rate targets; integrator steps per env step and env steps/s, with
              and without Kelvin-Voigt damping (leg.internal_damping, new code only).
  kernels     one right-hand side, Jacobian, factorization pair, solve pair and P-law refresh pair
              on a thesis state.
  cantilever  cantilever_tip_load, n = 17, local penalty, 10 s, P l^2/K_M = 1, 2, 5, 10:
              steps, wall, final tip against the static solution (new code; budget per run).
  scaling     wall per step per leg-node for N = 3 ... 243 legs (n = 5) and n = 3 ... 33 (N = 9),
              and n = 3 ... 33 with the local penalty (banded leg factorization for n >= 6).
  env_kernels (not in the default set) the kernels on a CiliaBot-v2 state under random base
              moments, and the wall of an env step split by kernel (cost x count).
  env_step    (not in the default set; its baseline must have the env step kernel, e.g.
              b4be6f9) microseconds per env.step outside the step kernel and in all:
              random rate targets, the thesis controller, random base moments on the -v1 ids.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
ROOT = HERE.parent.parent
SEED = 5
KV = 1e-3  # the Kelvin-Voigt time tried against the high modes [s]


# --------------------------------------------------------------------------- worker side


def _thesis(task: dict) -> dict:
    import numpy as np

    from cilia_gym import build_scene
    from cilia_gym.simulate import simulate

    scene = build_scene("thesis", task.get("overrides", []))
    simulate(scene, t_final=0.01, dt_out=0.01)
    result = simulate(scene, t_final=50.0, dt_out=0.05)
    stats = result.stats.__dict__ if hasattr(result.stats, "__dict__") else result.stats.as_dict()
    body = result.body
    row = {key: value for key, value in stats.items() if isinstance(value, (int, float))}
    row["us_per_step"] = 1e6 * row["wall_s"] / row["steps"]
    row["distance"] = float(body[-1, 1] - body[0, 1])
    reference = ROOT / "benchmarks" / "reference" / "thesis_T50_rtol1e-06.npz"
    if reference.exists() and not task.get("overrides"):
        ref = np.load(reference)
        ref_body = ref["body"]
        row["body_error_rel"] = float(np.max(np.hypot(*(body[:, :2] - ref_body[:, :2]).T)) / row["distance"])
    d = result.diagnostics()
    lags = np.array(result.summary()["final_phase_lags_deg"])
    row["final_lag_min_deg"], row["final_lag_max_deg"] = float(lags.min()), float(lags.max())
    row["max_abs_V"] = float(np.max(np.abs(d["V"])))
    row["max_abs_velocity"] = float(np.max(np.abs(d["qdot"])))
    return row


def _random(task: dict) -> dict:
    import gymnasium as gym
    import numpy as np

    import cilia_gym  # noqa: F401

    env_id = {"moment": "CiliaBot-v0", "rate": "CiliaBotRate-v0", "shear": "CiliaBotShear-v0"}[task["mode"]]
    kwargs = {"max_moment": 10.0} if task["mode"] == "moment" else {}
    if task.get("internal_damping"):
        kwargs["config_overrides"] = {"leg.internal_damping": task["internal_damping"]}
    env = gym.make(env_id, **kwargs).unwrapped
    rng = np.random.default_rng(SEED)
    env.reset(seed=0)
    env.step(rng.uniform(-1, 1, env.action_space.shape))  # compile / load the cache
    rng = np.random.default_rng(SEED)
    env.reset(seed=0)
    steps = 40
    start = time.perf_counter()
    done = 0
    while done < steps:
        _, _, terminated, truncated, info = env.step(rng.uniform(-1, 1, env.action_space.shape))
        done += 1
        if terminated or truncated:
            break
    wall = time.perf_counter() - start
    stats = env.solver_stats if hasattr(env, "solver_stats") else env._solver.stats  # old code: _solver
    return {"env_steps": done, "integrator_steps_per_env_step": stats.steps / done,
            "rejected_per_env_step": stats.rejected / done, "env_steps_per_s": done / wall,
            "ended": info.get("termination_reason", "")}


def _kernels(task: dict) -> dict:
    """Each kernel called in a compiled loop: no Python call overhead (unboxing the model
    alone costs ~7 us per call from Python)."""
    import numpy as np
    from numba import njit

    from cilia_gym import build_scene, system
    from cilia_gym.simulate import simulate

    @njit
    def repeat_rhs(model, inputs, y, mode, count):
        for _ in range(count):
            system.rhs_in_mode(model, inputs, y, mode)

    @njit
    def repeat_jacobian(model, inputs, y, mode, count):
        for _ in range(count):
            system.newton_blocks(model, inputs, y, mode)

    @njit
    def repeat_factor(model, blocks, c_real, c_complex, count):
        for _ in range(count):
            system.newton_factor(model, blocks, c_real)
            system.newton_factor(model, blocks, c_complex)

    @njit
    def repeat_refresh(model, inputs, real, complex_, c_real, c_complex, y, count):
        for _ in range(count):
            system.refresh_factor(model, inputs, real, c_real, y)
            system.refresh_factor(model, inputs, complex_, c_complex, y)

    @njit
    def repeat_solve(model, blocks, real, complex_, c_real, c_complex, b, count):
        for _ in range(count):
            system.newton_solve(model, blocks, real, c_real, b)
            system.newton_solve(model, blocks, complex_, c_complex, b + 0j)

    if "env" in task:
        model, inputs, y, env = _env_state(task["env"])
        h = 0.003  # a typical step under random actions
    else:
        scene = build_scene("thesis")
        y = simulate(scene, t_final=1.0, dt_out=1.0).y[-1]
        model, inputs, h = scene.model, scene.inputs, 0.01
    mode = system.contact_flags(model, y)
    c_real, c_complex = 3.6378 / h, (2.681 + 3.0504j) / h
    blocks = system.newton_blocks(model, inputs, y, mode)
    real = system.newton_factor(model, blocks, c_real)
    complex_ = system.newton_factor(model, blocks, c_complex)
    b = np.ones_like(y)

    def timed(fn, count):
        fn(1)
        start = time.perf_counter()
        fn(count)
        return 1e6 * (time.perf_counter() - start) / count

    row = {
        "rhs_us": timed(lambda n: repeat_rhs(model, inputs, y, mode, n), 5000),
        "jacobian_us": timed(lambda n: repeat_jacobian(model, inputs, y, mode, n), 2000),
        "factor_pair_us": timed(lambda n: repeat_factor(model, blocks, c_real, c_complex, n), 2000),
        "solve_pair_us": timed(lambda n: repeat_solve(model, blocks, real, complex_, c_real, c_complex, b, n), 5000),
        "refresh_pair_us": timed(lambda n: repeat_refresh(model, inputs, real, complex_, c_real, c_complex, y, n), 2000),
    }
    if "env" in task:
        row.update(_env_cost(env, row))
    return row


def _env_state(env_id: str):
    """(model, inputs, state, env) of a registered env after 20 seeded random actions."""
    import gymnasium as gym
    import numpy as np

    import cilia_gym  # noqa: F401
    from cilia_gym.envs.kernels import control_inputs

    env = gym.make(env_id).unwrapped
    env.reset(seed=0)
    rng = np.random.default_rng(SEED)
    for _ in range(20):
        action = rng.uniform(-1.0, 1.0, env.action_space.shape)
        env.step(action)
    inputs = control_inputs(env._base_inputs, env.layout, action)
    return env.scene.model, inputs, env._episode["y"].copy(), env


ENV_STEPS = 100


def _env_cost(env, kernel_us: dict) -> dict:
    """Wall and integrator counts per env step over ENV_STEPS seeded random actions, and the
    part of the wall the kernels explain (their cost on one state x their counts)."""
    import numpy as np

    env.reset(seed=0)
    rng = np.random.default_rng(SEED)
    start = time.perf_counter()
    for _ in range(ENV_STEPS):
        env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
    row = {"env_step_us": 1e6 * (time.perf_counter() - start) / ENV_STEPS}
    stats = env.solver_stats
    per_step = {name: getattr(stats, name) / ENV_STEPS
                for name in ("steps", "rhs_evals", "jac_evals", "factorizations", "linear_solves")}
    row.update({f"{name}_per_env_step": value for name, value in per_step.items()})
    shares = {"rhs_share_us": per_step["rhs_evals"] * kernel_us["rhs_us"],
              "jacobian_share_us": per_step["jac_evals"] * kernel_us["jacobian_us"],
              "factor_share_us": per_step["factorizations"] / 2 * kernel_us["factor_pair_us"],
              "solve_share_us": per_step["linear_solves"] / 2 * kernel_us["solve_pair_us"]}
    row.update(shares)
    row["unexplained_us"] = row["env_step_us"] - sum(shares.values())
    return row


def _cantilever(task: dict) -> dict:
    import numpy as np

    from cilia_gym import build_scene
    from cilia_gym.simulate import simulate
    from cilia_gym.statics import static_equilibrium

    overrides = [f"load.tip_force={50.0 * task['load']}", "leg.nodes=17", "penalty.mode=local",
                 f"leg.internal_damping={task['internal_damping']}"]
    scene = build_scene("cantilever_tip_load", overrides)
    simulate(scene, t_final=0.01, dt_out=0.01)
    result = simulate(scene, t_final=10.0, dt_out=1.0)
    static = static_equilibrium(scene, load_steps=20)
    tip = scene.legs_state(result.y[-1])[0][0][[-4, -2]]
    tip_static = scene.legs_state(static)[0][0][[-4, -2]]
    return {"steps": result.stats.steps, "wall_s": result.stats.wall_s,
            "tip_error": float(np.max(np.abs(tip - tip_static)))}


def _scaling(task: dict) -> dict:
    from cilia_gym import build_scene
    from cilia_gym.simulate import simulate

    overrides = [f"robot.legs={task['legs']}", f"leg.nodes={task['nodes']}", "robot.initial_state=metachronal",
                 f"penalty.mode={task['penalty']}"]
    scene = build_scene("thesis", overrides)
    simulate(scene, t_final=0.01, dt_out=0.01)
    result = simulate(scene, t_final=task["t_final"], dt_out=0.05)
    s = result.stats
    return {"steps": s.steps, "wall_s": s.wall_s,
            "us_per_step_per_leg_node": 1e6 * s.wall_s / s.steps / (task["legs"] * task["nodes"])}


ENV_STEP_CASES = (("CiliaBotRate-v1", "random"), ("CiliaBotRate-v1", "thesis"), ("CiliaBot-v1", "random"))


def _env_step(task: dict) -> dict:
    """Microseconds per ``env.step`` outside the step kernel (the time of a ``gym.make`` env's
    step minus that of its step kernel call) and in all (``"<case> total"``), ``task["steps"]``
    steps per case."""
    import gymnasium as gym
    import numpy as np

    import cilia_gym  # noqa: F401
    import cilia_gym.envs.ciliabot as module
    from cilia_gym.policies import ThesisPolicy

    row = {}
    for env_id, policy_name in ENV_STEP_CASES:
        env = gym.make(env_id)
        rng = np.random.default_rng(SEED)
        policy = ThesisPolicy(env) if policy_name == "thesis" else None
        observation, _ = env.reset(seed=0)
        for _ in range(3):  # compile / load the cache
            observation = env.step(policy.predict(observation)[0] if policy else rng.uniform(-1, 1, env.action_space.shape))[0]
        # step_robot until 8e99734, which moved boxing of the outcome's arrays from numba into Python
        kernel_name = "step_one" if hasattr(module, "step_one") else "step_robot"
        kernel, in_kernel = getattr(module, kernel_name), [0.0]

        def timed(*args, kernel=kernel, in_kernel=in_kernel):
            start = time.perf_counter()
            outcome = kernel(*args)
            in_kernel[0] += time.perf_counter() - start
            return outcome

        setattr(module, kernel_name, timed)
        in_step = 0.0
        for _ in range(task["steps"]):
            action = policy.predict(observation)[0] if policy else rng.uniform(-1, 1, env.action_space.shape)
            start = time.perf_counter()
            observation, _, terminated, truncated, _ = env.step(action)
            in_step += time.perf_counter() - start
            if terminated or truncated:
                observation, _ = env.reset()
        setattr(module, kernel_name, kernel)
        row[f"{env_id} {policy_name}"] = 1e6 * (in_step - in_kernel[0]) / task["steps"]
        row[f"{env_id} {policy_name} total"] = 1e6 * in_step / task["steps"]
    return row


DEFAULT_PARTS = "thesis,random,kernels,cantilever,scaling"
ALL_PARTS = DEFAULT_PARTS.split(",") + ["env_kernels", "env_step"]
ENV_KERNELS_ID = "CiliaBot-v2"  # base moments at full scale: local penalty, Kelvin-Voigt damping, reaction
WORKERS = {"thesis": _thesis, "random": _random, "kernels": _kernels, "cantilever": _cantilever, "scaling": _scaling,
           "env_step": _env_step}


# --------------------------------------------------------------------------- driver side


def run_worker(tree: Path, task: dict, timeout: float) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree)}
    try:
        done = subprocess.run([sys.executable, str(Path(__file__).resolve()), "--worker", json.dumps(task)],
                              env=env, capture_output=True, text=True, timeout=timeout)
    except subprocess.TimeoutExpired:
        return {"failed": f"did not finish in {timeout:g} s"}
    if done.returncode != 0:
        return {"failed": done.stderr.strip().splitlines()[-1] if done.stderr.strip() else f"exit {done.returncode}"}
    return json.loads(done.stdout.strip().splitlines()[-1])


def baseline_tree(commit: str) -> Path:
    path = Path("/tmp") / f"cilia_gym_baseline_{commit}"
    if not path.exists():
        subprocess.run(["git", "-C", str(ROOT), "worktree", "add", "--detach", "-f", str(path), commit],
                       check=True, capture_output=True)
    return path


def median_rows(rows: list[dict]) -> dict:
    failed = [row["failed"] for row in rows if "failed" in row]
    if failed:
        return {"failed": failed[0]}
    out = {}
    for key, value in rows[0].items():
        out[key] = statistics.median(row[key] for row in rows) if isinstance(value, (int, float)) else value
    return out


def measure(trees: dict, task: dict, repeats: int, timeout: float) -> dict:
    """{code: median row} with old and new runs interleaved."""
    runs = {name: [] for name in trees}
    for _ in range(repeats):
        for name, tree in trees.items():
            if not any("failed" in row for row in runs[name]):  # a run that failed is not retried
                runs[name].append(run_worker(tree, task, timeout))
    return {name: median_rows(rows) for name, rows in runs.items()}


def cell(row: dict, key: str, digits: int = 3) -> str:
    if "failed" in row:
        return row["failed"]
    value = row.get(key)
    if value is None:
        return "-"
    if isinstance(value, float):
        return f"{value:.{digits}g}"
    return str(value)


def ratio(old: dict, new: dict, key: str) -> str:
    if "failed" in old or "failed" in new or not new.get(key) or old.get(key) is None:
        return "-"
    return f"{old[key] / new[key]:.2f}"


def comparison_rows(result: dict, keys) -> list[str]:
    """Table rows ``| name | old | new | old / new |`` for (key, name) pairs."""
    return [f"| {name} | {cell(result['old'], key)} | {cell(result['new'], key)} | {ratio(result['old'], result['new'], key)} |"
            for key, name in keys]


def main() -> None:
    if len(sys.argv) > 2 and sys.argv[1] == "--worker":
        task = json.loads(sys.argv[2])
        print(json.dumps(WORKERS[task["part"]](task)))
        return
    sys.path.insert(0, str(ROOT))
    from benchmarks.common import announce_machine, write_report

    parser = argparse.ArgumentParser()
    parser.add_argument("--baseline", default="9b611e4", help="commit to compare against")
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--parts", default=DEFAULT_PARTS,
                        help="comma-separated, among " + ",".join(ALL_PARTS))
    args = parser.parse_args()
    parts = args.parts.split(",")
    unknown = sorted(set(parts) - set(ALL_PARTS))
    if unknown:
        parser.error(f"--parts: unknown {unknown}, expected names among {ALL_PARTS}")
    info = announce_machine()
    both = {"old": baseline_tree(args.baseline), "new": ROOT}
    new_only = {"new": ROOT}
    lines = [f"Old = commit {args.baseline}, new = this checkout; medians of {args.repeats} runs, old and new alternating.", ""]

    if "thesis" in parts:
        result = measure(both, {"part": "thesis"}, args.repeats, 600)
        kv = measure(new_only, {"part": "thesis", "overrides": [f"leg.internal_damping={KV}"]}, args.repeats, 600)["new"]
        keys = [("wall_s", "wall [s]"), ("steps", "steps"), ("rejected", "rejected"), ("rejected_error", "error test"),
                ("rejected_newton", "Newton"), ("rejected_event", "events"), ("newton_failures", "Newton failures"),
                ("rhs_evals", "rhs"), ("jac_evals", "Jacobians"), ("factorizations", "factorizations"),
                ("us_per_step", "us per step"), ("distance", "distance [m]"),
                ("final_lag_min_deg", "smallest neighbour lag at 50 s [deg]"),
                ("final_lag_max_deg", "largest neighbour lag at 50 s [deg]"), ("body_error_rel", "max body error / distance"),
                ("max_abs_V", "max abs V"), ("max_abs_velocity", "max abs velocity entry")]
        lines += ["## The 50 s thesis run (rtol = atol = 1e-2)", "",
                  f"| quantity | old | new | old / new | new, leg.internal_damping = {KV:g} s |", "|---|---|---|---|---|"]
        for key, name in keys:
            digits = 8 if key == "distance" else 3
            lines.append(f"| {name} | {cell(result['old'], key, digits)} | {cell(result['new'], key, digits)} "
                         f"| {ratio(result['old'], result['new'], key)} | {cell(kv, key, digits)} |")
        lines.append("")
        print("\n".join(lines), flush=True)

    if "random" in parts:
        lines += ["## Random actions, 40 env steps of 0.05 s (seeded), env default tolerance rtol = atol = 1e-2", "",
                  "| actions | code | leg.internal_damping [s] | integrator steps per env step | rejected per env step "
                  "| env steps/s | old / new (env steps/s) |", "|---|---|---|---|---|---|---|"]
        for mode in ("moment", "shear", "rate"):
            result = measure(both, {"part": "random", "mode": mode}, args.repeats, 900)
            kv = measure(both, {"part": "random", "mode": mode, "internal_damping": KV}, args.repeats, 900)
            label = {"moment": "base moments +-10 N m", "shear": "shear +-500 N/m", "rate": "rate targets +-1 rad/s"}[mode]
            for c, pair in ((0.0, result), (KV, kv)):
                for code in ("old", "new"):
                    row = pair[code]
                    speedup = ratio(pair["old"], row, "env_steps_per_s")
                    speedup = f"{1 / float(speedup):.2f}" if speedup != "-" else "-"  # env steps/s: higher is better
                    lines.append(f"| {label} | {code} | {c:g} | {cell(row, 'integrator_steps_per_env_step')} "
                                 f"| {cell(row, 'rejected_per_env_step')} | {cell(row, 'env_steps_per_s')} "
                                 f"| {speedup if code == 'new' else ''} |")
            print("\n".join(lines[-4:]), flush=True)
        lines.append("")

    if "kernels" in parts:
        result = measure(both, {"part": "kernels"}, args.repeats, 600)
        lines += ["## Kernels on a thesis state (9 legs, n = 5), microseconds per call", "",
                  "| kernel | old | new | old / new |", "|---|---|---|---|"]
        lines += comparison_rows(result, (("rhs_us", "right-hand side"), ("jacobian_us", "Jacobian (newton_blocks)"),
                          ("factor_pair_us", "real + complex factorization"), ("solve_pair_us", "real + complex solve"),
                          ("refresh_pair_us", "real + complex P-law refresh (interface refactorization)")))
        lines.append("")
        print("\n".join(lines[-8:]), flush=True)

    if "env_kernels" in parts:
        result = measure(both, {"part": "kernels", "env": ENV_KERNELS_ID}, args.repeats, 900)
        lines += [f"## Kernels on a {ENV_KERNELS_ID} state after 20 seeded random actions, microseconds per call, "
                  f"and where an env step's time goes ({ENV_STEPS} random actions; kernel cost x count)", "",
                  "| quantity | old | new | old / new |", "|---|---|---|---|"]
        lines += comparison_rows(result, (
            ("rhs_us", "right-hand side [us]"), ("jacobian_us", "Jacobian (newton_blocks) [us]"),
            ("factor_pair_us", "real + complex factorization [us]"), ("solve_pair_us", "real + complex solve [us]"),
            ("env_step_us", "wall per env step [us]"), ("steps_per_env_step", "integrator steps per env step"),
            ("rhs_share_us", "in right-hand sides, per env step [us]"), ("jacobian_share_us", "in Jacobians, per env step [us]"),
            ("factor_share_us", "in factorizations, per env step [us]"), ("solve_share_us", "in solves, per env step [us]"),
            ("unexplained_us", "the rest of an env step (driver, observation, reward) [us]")))
        lines.append("")
        print("\n".join(lines[-14:]), flush=True)

    if "cantilever" in parts:
        lines += ["## cantilever_tip_load, n = 17, local penalty, 10 s, scene tolerance (new code; one run with a 120 s budget at c = 0)", "",
                  "| P l^2 / K_M | leg.internal_damping [s] | steps | wall [s] | final tip - static [m] |",
                  "|---|---|---|---|---|"]
        for load in (1, 2, 5, 10):
            for c in (0.0, KV):
                row = measure(new_only, {"part": "cantilever", "load": load, "internal_damping": c},
                              1 if c == 0.0 else args.repeats, 120 if c == 0.0 else 300)["new"]
                lines.append(f"| {load} | {c:g} | {cell(row, 'steps')} | {cell(row, 'wall_s')} | {cell(row, 'tip_error', 2)} |")
                print(lines[-1], flush=True)
        lines.append("")

    if "scaling" in parts:
        lines += ["## Cost against size (metachronal start, 1 s, rtol = atol = 1e-2; 120 s budget per run)", "",
                  "| penalty | N | n | code | steps | wall [s] | us per step per leg-node |",
                  "|---|---|---|---|---|---|---|"]
        sizes = [("global", legs, 5) for legs in (3, 9, 27, 81, 243)]
        sizes += [(penalty, 9, nodes) for penalty in ("global", "local") for nodes in (3, 5, 9, 17, 33)
                  if (penalty, nodes) != ("global", 5)]
        for penalty, legs, nodes in sizes:
            task = {"part": "scaling", "legs": legs, "nodes": nodes, "penalty": penalty, "t_final": 1.0}
            result = measure(both, task, args.repeats, 120)
            for code in ("old", "new"):
                row = result[code]
                lines.append(f"| {penalty} | {legs} | {nodes} | {code} | {cell(row, 'steps')} | {cell(row, 'wall_s')} "
                             f"| {cell(row, 'us_per_step_per_leg_node')} |")
            print("\n".join(lines[-2:]), flush=True)
        lines.append("")

    if "env_step" in parts:
        result = measure(both, {"part": "env_step", "steps": 150}, args.repeats, 600)
        lines += ["## env.step outside the step kernel, microseconds per env step (150 steps per case)", "",
                  "| env, actions | old | new | old / new |", "|---|---|---|---|"]
        lines += comparison_rows(result, [(f"{env_id} {policy}",) * 2 for env_id, policy in ENV_STEP_CASES])
        lines += ["", "## env.step in all (kernel included), microseconds per env step (the same steps)", "",
                  "| env, actions | old | new | old / new |", "|---|---|---|---|"]
        lines += comparison_rows(result, [(f"{env_id} {policy} total",) * 2 for env_id, policy in ENV_STEP_CASES])
        lines.append("")
        print("\n".join(lines[-13:]), flush=True)

    name = "core_speed" if set(parts) == set(DEFAULT_PARTS.split(",")) else "core_speed_" + "_".join(parts)
    write_report(name, "The core against an earlier commit", info, lines)


if __name__ == "__main__":
    main()
