"""Sensitivity of the thesis robot under random piecewise-constant base moments.

    PYTHONPATH=. python benchmarks/random_moments.py

2 s, moments uniform in [-25, 25] N m per leg held over 0.05 s (seed 0), P-law off. Runs at
several tolerances (with and without the velocity-error scaling of the env) against an
rtol 1e-6 run. Measured 2026-12-13: all runs, even rtol 1e-3 / atol 1e-5, differ from the
rtol 1e-6 run by 0.3-0.8 m in the body position against a body excursion of 0.71 m, so
trajectory error is not a meaningful accuracy measure for this forcing (issue 4, case c).
"""
import time

import numpy as np
from cilia_gym import build_scene
from cilia_gym.solver import RadauSolver
sc = build_scene("thesis", ["controller.mode=none"])
model = sc.model._replace(has_base_moment=True)
rng = np.random.default_rng(0)
T = 2.0; dt = 0.05; steps = int(T/dt)
moments = 25.0 * rng.uniform(-1, 1, size=(steps, 9))
def run(rtol, atol, vet):
    s = RadauSolver(model, sc.inputs, 0.0, sc.y0, rtol=rtol, atol=atol, velocity_error_time=vet)
    t0 = time.time(); body = []
    for k in range(steps):
        s.inputs = sc.inputs._replace(base_moment=moments[k])
        s.advance((k+1)*dt, [])
        body.append(sc.legs_state(s.y)[2].copy())
    return np.array(body), time.time()-t0, s.stats.steps
ref, w, st = run(1e-6, 1e-9, 0.0); print("ref", w, st)
dist = np.abs(ref[:, 1]).max()
for rtol, atol, vet in [(1e-2,1e-2,0.0),(1e-2,1e-2,1.0),(1e-3,1e-3,1.0),(1e-2,1e-3,1.0),(1e-3,1e-5,0.0)]:
    b, w, st = run(rtol, atol, vet)
    print(rtol, atol, vet, f"wall={w:.2f} steps={st} err={np.abs(b[:, :2]-ref[:, :2]).max():.2e} (body excursion {dist:.3f})")
