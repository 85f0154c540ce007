"""Numbers quoted in the README's comparison with the thesis, from a thesis trajectory.

    python -m cilia_gym simulate thesis --out runs/thesis   # or: make demo
    python -m benchmarks.studies.thesis_findings [runs/thesis]
"""

from __future__ import annotations

import json
import sys
from pathlib import Path

import numpy as np

from cilia_gym.config import load_config
from cilia_gym.simulate import neighbour_phase_lags


def findings(run_dir: Path) -> dict:
    data = np.load(run_dir / "trajectory.npz")
    t, body, tips = data["t"], data["body"], data["tip"]
    terrain = load_config(run_dir / "config.yaml").terrain.x
    lags = neighbour_phase_lags(data["psi0"])
    out = {}
    for when in (10.0, 25.0, 50.0):
        k = int(np.argmin(np.abs(t - when)))
        out[f"lag_range_deg_at_{when:g}s"] = [round(float(lags[k].min()), 1), round(float(lags[k].max()), 1)]
    out["mean_lag_deg"] = round(float(lags.mean()), 2)
    after = t >= 5.0
    out["body_x_mean_after_5s"] = round(float(body[after, 0].mean()), 3)
    out["body_x_range_after_5s"] = [round(float(body[after, 0].min()), 3), round(float(body[after, 0].max()), 3)]
    out["body_x_range"] = [round(float(body[:, 0].min()), 3), round(float(body[:, 0].max()), 3)]
    out["theta_range_deg"] = [round(float(np.degrees(body[:, 2].min())), 2), round(float(np.degrees(body[:, 2].max())), 2)]
    out["max_tip_penetration_m"] = round(float((tips[..., 0] - terrain).max()), 4)
    return out


if __name__ == "__main__":
    print(json.dumps(findings(Path(sys.argv[1] if len(sys.argv) > 1 else "runs/thesis")), indent=2))
