"""Hand-designed base-moment controllers on CiliaBot-v2: the baseline of the moment studies.

    python -m benchmarks.studies.moment_baseline [--seconds 20] [--biases -5 -10 -20 -40]
        [--amplitudes 0 10 20] [--lags 90 -90] [--seed 0] [--grid-episodes 1] [--check-seeds 3]

A grid over the open-loop travelling wave of moments
(:class:`cilia_gym.policies.MetachronalMomentPolicy`: bias, amplitude, neighbour lag; the
thesis gait's period) on ``--grid-episodes`` episodes from seed ``--seed``, then the best
setting (the fastest of those none of whose episodes ended early), the sampled
thesis P-law (``ThesisPolicy`` in moment mode, its default gain) and zero moments on
``--check-seeds`` held-out episodes (seeds 100, 101, ...), with ``agents.evaluate``'s
metrics. Writes ``benchmarks/results/moment_baseline.md``.
"""

from __future__ import annotations

import argparse
import itertools

from agents.evaluate import evaluate_policy_metrics

from ..common import announce_machine, write_report

ENV_ID = "CiliaBot-v2"
HELD_OUT_SEED = 100
COLUMNS = (("forward_speed", "speed [m/s]", ".3f"), ("cost_of_transport", "CoT", ".2f"),
           ("wave_order", "wave order", ".2f"), ("turning_fraction", "turning fraction", ".2f"),
           ("fraction_ended_early", "ended early", ".2f"))


def cells(summary: dict) -> str:
    return " | ".join(f"{summary[key]:{spec}}" if key == "fraction_ended_early"
                      else f"{summary[key]['mean']:{spec}} ± {summary[key]['std']:{spec}}" for key, _, spec in COLUMNS)


def held_out_rows(env_id: str, episodes: int, policies) -> list[str]:
    """The held-out section: for each (name, policy, policy kwargs, env kwargs), ``episodes``
    episodes from seed HELD_OUT_SEED with agents.evaluate's metrics."""
    label = " | ".join(name for _, name, _ in COLUMNS)
    lines = ["", f"## Held out: {episodes} episodes from seed {HELD_OUT_SEED}", "",
             f"| policy | {label} |", "|---|" + "---|" * len(COLUMNS)]
    for name, policy, policy_kwargs, env_kwargs in policies:
        _, summary = evaluate_policy_metrics(env_id, env_kwargs, policy, episodes, HELD_OUT_SEED,
                                             policy_kwargs=policy_kwargs)
        lines.append(f"| {name} | {cells(summary)} |")
        print(lines[-1], flush=True)
    return lines


def grid_rows(env_id: str, env_kwargs: dict, policy: str, settings: list[dict], seed: int,
              episodes: int = 1) -> tuple[list[str], dict]:
    """``episodes`` episodes from seed ``seed`` per policy-kwargs dict of ``settings``: the
    table rows (the setting's values, then :data:`COLUMNS`) and the fastest setting none of
    whose episodes ended early."""
    rows, best_speed, best = [], -float("inf"), settings[0]
    for kwargs in settings:
        _, summary = evaluate_policy_metrics(env_id, env_kwargs, policy, episodes, seed, policy_kwargs=kwargs)
        rows.append("| " + " | ".join(f"{value:g}" for value in kwargs.values()) + f" | {cells(summary)} |")
        print(rows[-1], flush=True)
        if summary["fraction_ended_early"] == 0.0 and summary["forward_speed"]["mean"] > best_speed:
            best_speed, best = summary["forward_speed"]["mean"], kwargs
    return rows, best


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--biases", type=float, nargs="+", default=[-5.0, -10.0, -20.0, -40.0])
    parser.add_argument("--amplitudes", type=float, nargs="+", default=[0.0, 10.0, 20.0])
    parser.add_argument("--lags", type=float, nargs="+", default=[90.0, -90.0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--grid-episodes", type=int, default=1)
    parser.add_argument("--check-seeds", type=int, default=3)
    args = parser.parse_args()
    info = announce_machine()
    env_kwargs = {"episode_seconds": args.seconds}
    label = " | ".join(name for _, name, _ in COLUMNS)
    lines = [f"`{ENV_ID}` (max_moment 40 N m), episodes of {args.seconds:g} s; mean ± std over episodes.", "",
             f"## Grid, {args.grid_episodes} episode(s) from seed {args.seed}", "",
             f"| bias [N m] | amplitude [N m] | lag [deg] | {label} |", "|---|---|---|" + "---|" * len(COLUMNS)]
    # without a wave (amplitude 0) the lag does nothing
    settings = [{"bias": bias, "amplitude": amplitude, "lag_deg": lag}
                for bias, amplitude, lag in itertools.product(args.biases, args.amplitudes, args.lags)
                if amplitude != 0.0 or lag == args.lags[0]]
    rows, best = grid_rows(ENV_ID, env_kwargs, "metachronal_moment", settings, args.seed, args.grid_episodes)
    lines += rows
    lines += held_out_rows(ENV_ID, args.check_seeds,
                           [("metachronal_moment " + str(best), "metachronal_moment", best, env_kwargs),
                            ("thesis (sampled P-law)", "thesis", None, env_kwargs), ("zero", "zero", None, env_kwargs)])
    write_report("moment_baseline", "Hand-designed base-moment controllers", info, lines)


if __name__ == "__main__":
    main()
