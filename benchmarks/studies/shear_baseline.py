"""Hand-designed internal-shear controllers on CiliaBotShear-v2: can cilia-like shear walk the robot?

    python -m benchmarks.studies.shear_baseline [--seconds 20] [--biases 0 250]
        [--amplitudes 250 500] [--frequencies 0.25 1] [--lags 90 -90] [--lags-along-leg 0 90 -90]
        [--seed 0] [--check-seeds 3]

A grid over the open-loop travelling wave of shear densities
(:class:`cilia_gym.policies.MetachronalShearPolicy`: bias, amplitude, frequency, neighbour
lag, and the lag along each leg: 0 = the same density along the leg, else a bending wave
along it; clipped at the env's max_shear = 500 N/m), on one episode of seed ``--seed``;
then the fastest setting, zero shear and random shear on ``--check-seeds`` held-out
episodes (seeds 100, 101, ...), with ``agents.evaluate``'s metrics, and the fastest setting
again over episodes twice as long: a speed that halves there is a one-off displacement
(e.g. the legs curling once), not a gait. It also states the largest internal
bending moment the shear can exert, a f l: the moment a F(s) of Eq. 3.13, F(s) = -int_s^l f,
at the base for a uniform density f at full scale (filament spacing a, leg length l).
Writes ``benchmarks/results/shear_baseline.md``.
"""

from __future__ import annotations

import argparse
import itertools

import gymnasium as gym


from ..common import announce_machine, write_report
from .moment_baseline import COLUMNS, grid_rows, held_out_rows

ENV_ID = "CiliaBotShear-v2"


def main() -> None:
    parser = argparse.ArgumentParser()
    parser.add_argument("--seconds", type=float, default=20.0)
    parser.add_argument("--biases", type=float, nargs="+", default=[0.0, 250.0])
    parser.add_argument("--amplitudes", type=float, nargs="+", default=[250.0, 500.0])
    parser.add_argument("--frequencies", type=float, nargs="+", default=[0.25, 1.0])
    parser.add_argument("--lags", type=float, nargs="+", default=[90.0, -90.0])
    parser.add_argument("--lags-along-leg", type=float, nargs="+", default=[0.0, 90.0, -90.0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--check-seeds", type=int, default=3)
    args = parser.parse_args()
    info = announce_machine()
    env = gym.make(ENV_ID).unwrapped
    leg = env.scene.config.leg
    largest_moment = leg.filament_spacing * env.max_shear * leg.length
    env_kwargs = {"episode_seconds": args.seconds}
    label = " | ".join(name for _, name, _ in COLUMNS)
    lines = [f"`{ENV_ID}` (max_shear {env.max_shear:g} N/m), episodes of {args.seconds:g} s; mean ± std over "
             "episodes.", "",
             f"The largest internal bending moment the shear can exert (Eq. 3.13, at the base, a uniform density "
             f"at full scale): a f l = {leg.filament_spacing:g} m x {env.max_shear:g} N/m x {leg.length:g} m = "
             f"{largest_moment:g} N m per leg. It bends the leg against its own base; the base moments of "
             "CiliaBot-v2 (up to 40 N m) turn the leg against the body.", "",
             f"## Grid, one episode (seed {args.seed})", "",
             f"| bias [N/m] | amplitude [N/m] | frequency [Hz] | lag [deg] | lag along the leg [deg] | {label} |",
             "|---|---|---|---|---|" + "---|" * len(COLUMNS)]
    settings = [{"bias": bias, "amplitude": amplitude, "frequency": frequency, "lag_deg": lag, "lag_along_leg_deg": along}
                for bias, amplitude, frequency, lag, along in itertools.product(
                    args.biases, args.amplitudes, args.frequencies, args.lags, args.lags_along_leg)]
    rows, best = grid_rows(ENV_ID, env_kwargs, "metachronal_shear", settings, args.seed)
    lines += rows
    longer = {"episode_seconds": 2 * args.seconds}
    lines += held_out_rows(ENV_ID, args.check_seeds,
                           [("metachronal_shear " + str(best), "metachronal_shear", best, env_kwargs),
                            (f"the same, {2 * args.seconds:g} s episodes", "metachronal_shear", best, longer),
                            ("zero", "zero", None, env_kwargs), ("random", "random", None, env_kwargs)])
    write_report("shear_baseline", "Hand-designed internal-shear controllers", info, lines)


if __name__ == "__main__":
    main()
