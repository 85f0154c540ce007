"""Command line: ``python -m cilia_gym simulate CONFIG [options]``."""

from __future__ import annotations

import argparse
import json
import sys

from .config import SOLVER_METHODS, ConfigError, load_config
from .solver import SimulationDiverged


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m cilia_gym")
    sub = parser.add_subparsers(dest="command", required=True)
    run = sub.add_parser("simulate", help="run a scene and write trajectory.npz, summary.json and figures")
    run.add_argument("config", help="scene name (e.g. thesis, cantilever_gravity) or path to a YAML file")
    run.add_argument("--t-final", type=float)
    run.add_argument("--dt-out", type=float)
    run.add_argument("--rtol", type=float)
    run.add_argument("--atol", type=float)
    run.add_argument("--method", choices=SOLVER_METHODS)
    run.add_argument("--out", default=None, help="output directory (default runs/<scene name>)")
    run.add_argument("--set", dest="overrides", action="append", default=[], metavar="KEY=VALUE",
                     help="override a config key, e.g. --set leg.bending_rigidity=100 (repeatable)")
    run.add_argument("--no-figures", action="store_true", help="skip figures and animation")
    args = parser.parse_args(argv)

    from .scene import build_scene
    from .simulate import simulate

    try:
        config = load_config(args.config, args.overrides)
        scene = build_scene(config)
        result = simulate(scene, t_final=args.t_final, dt_out=args.dt_out, rtol=args.rtol, atol=args.atol,
                          method=args.method, progress=True)
    except ConfigError as error:
        print(f"error: {error}", file=sys.stderr)
        return 2
    except SimulationDiverged as error:
        print(f"error: simulation stopped: {error}", file=sys.stderr)
        return 3
    out = result.save(args.out or f"runs/{config.scene.name}")
    if not args.no_figures:
        from .plotting import make_figures

        for path in make_figures(result, out):
            print(f"wrote {path}")
    summary = result.summary()
    keys = ["scene", "odes", "t_final", "wall_s", "compile_s", "steps", "rejected", "max_abs_V", "max_local_stretch",
            "distance_travelled", "mean_forward_speed", "mean_phase_lag_deg", "contact_switches"]
    print(json.dumps({k: summary[k] for k in keys if k in summary}, indent=2))
    print(f"wrote {out}/trajectory.npz, {out}/summary.json")
    return 0


if __name__ == "__main__":
    sys.exit(main())
