"""Tight-tolerance reference solutions, stored compressed under benchmarks/reference/.

    python -m benchmarks.validation.reference thesis --rtol 1e-6 --t-final 50
    python -m benchmarks.validation.reference cantilever_gravity --rtol 1e-9 --t-final 2

Each file holds the output times, the body pose (when the scene has a body), the leg tips
and the solver statistics; a second tolerance (10x looser) is run alongside and its
deviation stored, as evidence of the reference's own accuracy.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

import numpy as np

from cilia_gym import build_scene
from cilia_gym.simulate import simulate

from ..common import REFERENCE

HERE = REFERENCE


def reference_path(scene: str, t_final: float, rtol: float) -> Path:
    return HERE / f"{scene}_T{t_final:g}_rtol{rtol:g}.npz"


def compute(scene_name: str, t_final: float, rtol: float, dt_out: float, overrides=()) -> Path:
    scene = build_scene(scene_name, list(overrides))  # the config is re-read with max_steps below
    runs = {}
    for tol in (rtol, 10 * rtol):
        start = time.perf_counter()
        result = simulate(scene.config.override({"solver.max_steps": 10**9}), t_final=t_final, dt_out=dt_out,
                          rtol=tol, atol=tol * 1e-3)
        runs[tol] = (result, time.perf_counter() - start)
    ref, wall = runs[rtol]
    check, _ = runs[10 * rtol]
    d_ref, d_check = ref.diagnostics(), check.diagnostics()
    tip_dev = float(np.max(np.abs(d_ref["tip"] - d_check["tip"])))
    out = {"t": ref.t, "tip": d_ref["tip"], "psi0": d_ref["psi0"], "y_final": ref.y[-1]}
    meta = {"scene": scene_name, "t_final": t_final, "rtol": rtol, "atol": rtol * 1e-3, "wall_s": wall,
            "steps": ref.stats.steps, "check_rtol": 10 * rtol, "check_tip_max_deviation": tip_dev,
            "overrides": list(overrides)}
    if "body" in d_ref:
        out["body"] = d_ref["body"]
        meta["check_body_max_deviation"] = float(np.max(np.abs(d_ref["body"] - d_check["body"])))
    HERE.mkdir(parents=True, exist_ok=True)
    path = reference_path(scene_name, t_final, rtol)
    np.savez_compressed(path, **out, meta=json.dumps(meta))
    print(json.dumps(meta, indent=2))
    return path


def load(scene_name: str, t_final: float, rtol: float) -> dict:
    data = np.load(reference_path(scene_name, t_final, rtol))
    out = {k: data[k] for k in data.files if k != "meta"}
    out["meta"] = json.loads(str(data["meta"]))
    return out


if __name__ == "__main__":
    parser = argparse.ArgumentParser()
    parser.add_argument("scene")
    parser.add_argument("--t-final", type=float, required=True)
    parser.add_argument("--rtol", type=float, required=True)
    parser.add_argument("--dt-out", type=float, default=0.05)
    parser.add_argument("--set", dest="overrides", action="append", default=[])
    args = parser.parse_args()
    compute(args.scene, args.t_final, args.rtol, args.dt_out, args.overrides)
