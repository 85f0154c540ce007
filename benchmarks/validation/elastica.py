"""Large-deflection tip load: finite elements against the exact elastica.

    python -m benchmarks.validation.elastica

Static equilibria (cilia_gym.statics) of the cantilever_tip_load scene for
P l^2/K_M in {1, 2, 5, 10}, n in {3, 5, 9, 17}, with the local and the thesis' global
inextensibility penalty; errors in axial shortening, transverse deflection and tip angle
against the shooting solution of cilia_gym.analytic. Writes benchmarks/results/elastica.md.
"""

from __future__ import annotations


import numpy as np

from cilia_gym import build_scene
from cilia_gym.analytic import elastica_tip_load
from cilia_gym.statics import EquilibriumNotFound, static_equilibrium

from ..common import RESULTS

OUT = RESULTS / "elastica.md"


def tip_errors(load_parameter: float, nodes: int, mode: str) -> tuple[float, float, float] | None:
    scene = build_scene(
        "cantilever_tip_load", [f"load.tip_force={50.0 * load_parameter}", f"leg.nodes={nodes}", f"penalty.mode={mode}"]
    )
    try:
        y = static_equilibrium(scene, load_steps=40)
    except EquilibriumNotFound:
        return None
    q = scene.legs_state(y)[0][0]
    ref = elastica_tip_load(load_parameter)
    return (
        abs((1.0 - q[-2]) - ref.axial_shortening),
        abs(q[-4] - ref.transverse_deflection),
        abs(np.arctan2(q[-3], q[-1]) - ref.tip_angle),
    )


def main() -> None:
    lines = ["# Tip-loaded cantilever vs the exact elastica", "", "Command: `python -m benchmarks.validation.elastica`", "",
             "Errors (nondimensional, divided by l; tip angle in rad) of the static FE solution.", "",
             "| P l^2/K_M | penalty | n | axial shortening | transverse deflection | tip angle |", "|---|---|---|---|---|---|"]
    for load in (1.0, 2.0, 5.0, 10.0):
        for mode in ("local", "global"):
            for nodes in (3, 5, 9, 17):
                errors = tip_errors(load, nodes, mode)
                cells = ["no equilibrium found"] * 3 if errors is None else [f"{e:.2e}" for e in errors]
                lines.append(f"| {load:g} | {mode} | {nodes} | " + " | ".join(cells) + " |")
                print(lines[-1], flush=True)
    OUT.parent.mkdir(parents=True, exist_ok=True)
    OUT.write_text("\n".join(lines) + "\n")
    print(f"wrote {OUT}")


if __name__ == "__main__":
    main()
