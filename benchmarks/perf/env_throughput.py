"""Env steps per second: single envs (with the solver / Python split), the native vector env
at K robots, and SB3's SubprocVecEnv with 2 workers as the baseline of a 2-core machine.

    python -m benchmarks.perf.env_throughput [--steps 200] [--repeats 3] [--counts 1,4,16,64] [--parts single,batched,python,model] [--model PATH]

Random actions (uniform in [-1, 1], seeded) at the full scale of the registered default;
medians over ``--repeats`` runs, each started with reset(seed=0) after a warm-up step (the
numba cache load is not timed). "solver" is the time inside the step kernel
(:func:`cilia_gym.envs.kernels.step_one`, including the call's argument conversion),
"outside the kernel" the rest of ``env.step``, and "policy and loop" the time spent outside
``env.step`` (the action, the benchmark loop, resets). Episode ends are reset and counted. The parallel speed-up of the native vector env is measured on the
same K robots (same trajectories) with one numba thread and with all cores. The ``python``
part splits the Python per env step into the Python code itself (the kernel stubbed) and
the cache refills after a real kernel call (see :class:`KernelTimer`). The ``model`` part
gives single-env rows under trained models' actions (``--model PATH``, on the model's env). Result:
``benchmarks/results/env_throughput.md`` (``env_throughput_<parts>.md`` for other parts).
"""

from __future__ import annotations

import argparse
import statistics
import time

import gymnasium as gym
import numpy as np

import cilia_gym  # noqa: F401  (registers the environments)
from cilia_gym.policies import ThesisPolicy

from ..common import announce_machine, log, markdown_table, write_report

SINGLE = [("CiliaBot-v2", "random", {}), ("CiliaBotReduced-v2", "random", {}), ("CiliaBotRate-v2", "random", {}),
          ("CiliaBotRate-v2", "thesis", {}), ("CiliaBotShear-v2", "random", {}),
          ("CiliaBot-v2", "random", {"rtol": 0.1, "atol": 0.1, "velocity_error_time": 1.0})]
VECTOR_IDS = ["CiliaBot-v2", "CiliaBotRate-v2", "CiliaBotShear-v2"]
#: megabytes read between stubbed kernel calls: more than the last-level cache, as after a real kernel call
FLUSH_MB = 64
#: SolverStats fields reported per env step (where the kernel's time goes)
SOLVER_COUNTS = ("steps", "rejected_error", "rejected_newton", "rejected_event", "newton_iterations", "newton_failures",
                 "rhs_evals", "jac_evals", "factorizations", "linear_solves", "contact_switches")


class KernelTimer:
    """Wraps a step kernel the env calls (``step_one`` of the single env, ``step_batch`` of
    the vector env; both write their arrays into their last argument) and adds up its wall
    time; ``last`` is that of the latest call.

    With ``stub`` set, the kernel runs once and later calls write that first outcome,
    after reading ``flush_mb`` megabytes of memory (the caches a real kernel call leaves
    behind), so that only the Python around the kernel is left to time."""

    def __init__(self, module_name: str = "ciliabot", kernel: str = "step_one", stub: bool = False,
                 flush_mb: float = 0.0):
        import importlib

        self.module = importlib.import_module(f"cilia_gym.envs.{module_name}")
        self.kernel = kernel
        self.original = getattr(self.module, kernel)
        self.seconds = self.last = 0.0
        self.stub = stub
        self.flush = np.ones(int(flush_mb * 2**20 / 8))
        self.outcome = None

    def __enter__(self):
        def timed(*args):
            start = time.perf_counter()
            if not self.stub:
                result = self.original(*args)
            elif self.outcome is None:
                result = self.original(*args)
                self.outcome = result, [field.copy() for field in args[-1]]
            else:
                result, arrays = self.outcome
                for field, first in zip(args[-1], arrays):
                    field[...] = first
            if self.flush.size:
                self.flush.sum()
            self.last = time.perf_counter() - start
            self.seconds += self.last
            return result

        setattr(self.module, self.kernel, timed)
        return self

    def __exit__(self, *exc):
        setattr(self.module, self.kernel, self.original)


def single_run(env_id: str, policy_name: str, kwargs: dict, steps: int) -> dict:
    """``policy_name``: "random", "thesis" or a trained model's path (deterministic actions)."""
    env = gym.make(env_id, **kwargs)
    rng = np.random.default_rng(0)
    if policy_name == "thesis":
        policy = ThesisPolicy(env)
    elif policy_name == "random":
        policy = None
    else:
        from agents.evaluate import load_policy

        policy = load_policy(policy_name, env, env_id, kwargs, 0)

    def act(obs):
        return policy.predict(obs, deterministic=True)[0] if policy else rng.uniform(-1.0, 1.0, env.action_space.shape)

    obs, _ = env.reset(seed=0)
    env.step(act(obs))
    obs, _ = env.reset(seed=0)
    counts = dict.fromkeys(SOLVER_COUNTS, 0)  # the integrator's counts summed over the episodes
    ends = 0
    in_step = 0.0

    def add_episode_counts():
        episode = env.unwrapped.solver_stats.as_dict()
        for key in counts:
            counts[key] += episode[key]

    with KernelTimer() as timer:
        start = time.perf_counter()
        for _ in range(steps):
            action = act(obs)
            step_start = time.perf_counter()
            obs, _, terminated, truncated, info = env.step(action)
            in_step += time.perf_counter() - step_start
            if terminated or truncated:
                add_episode_counts()
                ends += 1
                obs, _ = env.reset()
        wall = time.perf_counter() - start
    add_episode_counts()
    return {"steps_per_s": steps / wall, "integrator_steps": counts["steps"] / steps,
            "switches": counts["contact_switches"] / steps, "solver_us": 1e6 * timer.seconds / steps,
            "python_us": 1e6 * (in_step - timer.seconds) / steps, "outside_us": 1e6 * (wall - in_step) / steps,
            "ends": ends, "us_per_integrator_step": 1e6 * timer.seconds / max(counts["steps"], 1),
            **{f"{key}_per_step": value / steps for key, value in counts.items()}}


def python_us(env_id: str, steps: int, stub: bool = False, flush_mb: float = 0.0) -> float:
    """Median over ``steps`` random-action steps of the single env's Python per env step
    (``env.step`` minus the kernel), with the real kernel or a :class:`KernelTimer` stub."""
    env = gym.make(env_id)
    rng = np.random.default_rng(0)
    env.reset(seed=0)
    env.step(rng.uniform(-1.0, 1.0, env.action_space.shape))
    samples = []
    with KernelTimer(stub=stub, flush_mb=flush_mb) as timer:
        for _ in range(steps):
            action = rng.uniform(-1.0, 1.0, env.action_space.shape)
            start = time.perf_counter()
            _, _, terminated, truncated, _ = env.step(action)
            samples.append(time.perf_counter() - start - timer.last)
            if terminated or truncated:
                env.reset()
    return 1e6 * statistics.median(samples)


def batched_python_us(env_id: str, count: int, steps: int) -> float:
    """Median of the native vector env's Python per robot and env step (``step`` minus
    :func:`~cilia_gym.envs.kernels.step_batch`), random actions, same-step autoreset."""
    vec = gym.make_vec(env_id, num_envs=count, vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(0)
    vec.reset(seed=0)
    vec.step(rng.uniform(-1.0, 1.0, vec.action_space.shape))
    samples = []
    with KernelTimer("vector", "step_batch") as timer:
        for _ in range(max(3, steps // count)):
            actions = rng.uniform(-1.0, 1.0, vec.action_space.shape)
            start = time.perf_counter()
            vec.step(actions)
            samples.append((time.perf_counter() - start - timer.last) / count)
    return 1e6 * statistics.median(samples)


def vector_run(env_id: str, count: int, steps: int, threads: int | None = None) -> float:
    import numba

    numba.set_num_threads(threads or numba.config.NUMBA_NUM_THREADS)
    vec = gym.make_vec(env_id, num_envs=count, vectorization_mode="vector_entry_point")
    rng = np.random.default_rng(0)
    vec.reset(seed=0)
    vec.step(rng.uniform(-1.0, 1.0, vec.action_space.shape))
    rounds = max(2, steps // count)
    start = time.perf_counter()
    for _ in range(rounds):
        vec.step(rng.uniform(-1.0, 1.0, vec.action_space.shape))
    rate = rounds * count / (time.perf_counter() - start)
    numba.set_num_threads(numba.config.NUMBA_NUM_THREADS)
    return rate


def subproc_run(env_id: str, steps: int) -> float:
    from stable_baselines3.common.env_util import make_vec_env
    from stable_baselines3.common.vec_env import SubprocVecEnv

    vec = make_vec_env(f"cilia_gym:{env_id}", n_envs=2, seed=0, vec_env_cls=SubprocVecEnv)
    rng = np.random.default_rng(0)
    vec.reset()
    vec.step(rng.uniform(-1.0, 1.0, (2, *vec.action_space.shape)))
    rounds = max(2, steps // 2)
    start = time.perf_counter()
    for _ in range(rounds):
        vec.step(rng.uniform(-1.0, 1.0, (2, *vec.action_space.shape)))
    rate = 2 * rounds / (time.perf_counter() - start)
    vec.close()
    return rate


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--counts", default="1,4,16,64", help="robots per native vector env")
    parser.add_argument("--parts", default="single,batched", help="of single, batched, python, model")
    parser.add_argument("--model", action="append", default=[],
                        help="for --parts model: a single-env row under this trained model's deterministic actions, "
                             "on its env (repeatable)")
    args = parser.parse_args()
    if args.repeats < 3:
        parser.error("--repeats: at least 3 runs are needed for a median")
    info = announce_machine()
    parts = args.parts.split(",")
    single_rows, vector_rows, lines = [], [], []
    rows = list(SINGLE) if "single" in parts else []
    if "model" in parts:
        from agents.evaluate import resolve_env

        if not args.model:
            parser.error("--parts model: name the trained models with --model PATH")
        for model in args.model:
            env_id, env_kwargs = resolve_env(model, None, None)
            rows.append((env_id, model, env_kwargs))
    for env_id, policy, kwargs in rows:
        runs = [single_run(env_id, policy, kwargs, args.steps) for _ in range(args.repeats)]
        row = {"env": env_id, "policy": policy, "kwargs": str(kwargs) if kwargs else "",
               **{key: statistics.median(r[key] for r in runs) for key in runs[0]}}
        log(str(row))
        single_rows.append(row)
    python_rows = []
    for env_id in VECTOR_IDS if "python" in parts else []:
        row = {"env": env_id, "stub": python_us(env_id, 20 * args.steps, stub=True),
               "stub_flushed": python_us(env_id, 20 * args.steps, stub=True, flush_mb=FLUSH_MB),
               "real": python_us(env_id, args.steps), "batched": batched_python_us(env_id, 16, 16 * args.steps)}
        log(str(row))
        python_rows.append(row)
    counts = [int(c) for c in args.counts.split(",")]
    for env_id in VECTOR_IDS if "batched" in parts else []:
        row = {"env": env_id}
        for count in counts:
            row[f"K{count}"] = statistics.median(vector_run(env_id, count, args.steps) for _ in range(args.repeats))
        largest = max(counts)
        row["one_thread"] = statistics.median(vector_run(env_id, largest, args.steps, threads=1)
                                              for _ in range(args.repeats))
        row["speedup"] = row[f"K{largest}"] / row["one_thread"]
        row["subproc"] = statistics.median(subproc_run(env_id, args.steps) for _ in range(args.repeats))
        log(str(row))
        vector_rows.append(row)
    if single_rows:
        lines += ["## Single env", "", f"{args.steps} env steps per run, control_dt 0.05 s, medians of {args.repeats} runs.", ""]
        lines += markdown_table(single_rows, [("env", "env"), ("policy", "actions"), ("kwargs", "kwargs"),
                                              ("steps_per_s", "env steps/s"),
                                              ("integrator_steps", "integrator steps / env step"),
                                              ("switches", "contact switches / env step"),
                                              ("solver_us", "solver [us / env step]"),
                                              ("python_us", "env.step outside the kernel [us]"),
                                              ("outside_us", "policy and loop [us]"), ("ends", "episode ends")])
        lines += ["", "Where the kernel's time goes: the integrator's counts per env step (the same runs; "
                  "factorizations count the real and the complex one).", ""]
        lines += markdown_table(single_rows, [("env", "env"), ("policy", "actions"), ("kwargs", "kwargs"),
                                              ("us_per_integrator_step", "kernel [us] / integrator step")]
                                + [(f"{key}_per_step", key.replace("_", " ")) for key in SOLVER_COUNTS])
    if vector_rows:
        largest = max(counts)
        lines += ["", "## Batched", "", f"Random actions, about {args.steps} env steps per run; env steps/s summed over "
                  f"the robots. `1 thread` runs the same K = {largest} robots with one numba thread (the same "
                  "trajectories), so the speed-up is the parallel one; `SubprocVecEnv` is SB3's with 2 worker "
                  "processes of the single env (different trajectories, so compare it with K = 1..4).", ""]
        lines += markdown_table(vector_rows, [("env", "env")] + [(f"K{c}", f"native, K = {c}") for c in counts]
                                + [("one_thread", f"native, K = {largest}, 1 thread"),
                                   ("speedup", "parallel speed-up"), ("subproc", "SubprocVecEnv, 2 workers")])
    if python_rows:
        lines += ["", "## Python per env step", "", "Medians over the steps of one run, random actions, microseconds: "
                  "`env.step` minus the step kernel. *Stub*: the kernel replaced by its first outcome (the same "
                  "Python work, warm caches); *stub after a flush*: the same after reading "
                  f"{FLUSH_MB} MB, as a real kernel call that evicts the caches would; *real kernel*: "
                  f"{args.steps} steps with the kernel; *native vector env*: its `step` minus "
                  "`step_batch`, per robot, K = 16.", ""]
        lines += markdown_table(python_rows, [("env", "env"), ("stub", "stub"),
                                              ("stub_flushed", f"stub after a {FLUSH_MB} MB flush"),
                                              ("real", "real kernel"), ("batched", "native vector env, per robot")])
    name = "env_throughput" if set(parts) == {"single", "batched"} else "env_throughput_" + "_".join(parts)
    path = write_report(name, "Env throughput (CiliaBot-v2)", info, lines)
    log(f"wrote {path}")


if __name__ == "__main__":
    main()
