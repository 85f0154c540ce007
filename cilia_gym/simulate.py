"""Run a scene and collect its trajectory, diagnostics and solver statistics."""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from .config import ConfigError, SceneConfig
from .solver import RadauSolver, SolverStats
from .scene import Scene, basal_angles, build_scene, inextensibility_measure, max_local_stretch, tip_positions
from .system import dense_jacobian, rhs

SCIPY_METHODS = {"scipy-Radau": "Radau", "scipy-BDF": "BDF", "scipy-LSODA": "LSODA", "scipy-RK45": "RK45"}
#: explicit: no Jacobian, and a step bounded by stability (~3 / |lambda|max; the P-law's
#: ~2.5e7 1/s on the thesis robot), for comparisons only
EXPLICIT_METHODS = ("scipy-RK45",)


@dataclass
class SimulationResult:
    scene: Scene
    t: np.ndarray  # (T,)
    y: np.ndarray  # (T, 2 nq) states
    stats: SolverStats
    compile_s: float  # first call: numba compilation or cache load
    method: str
    rtol: float
    atol: float

    @property
    def q_legs(self) -> np.ndarray:
        return np.array([self.scene.legs_state(y)[0] for y in self.y])

    @property
    def qdot_legs(self) -> np.ndarray:
        return np.array([self.scene.legs_state(y)[1] for y in self.y])

    @property
    def body(self) -> np.ndarray | None:
        if self.scene.model.body_mode != 2:
            return None
        return np.array([self.scene.legs_state(y)[2] for y in self.y])

    def diagnostics(self) -> dict[str, np.ndarray]:
        q_legs = self.q_legs
        nq = self.scene.n_positions
        out = {
            "t": self.t,
            "q": self.y[:, :nq],
            "qdot": self.y[:, nq:],
            "q_legs": q_legs,
            "tip": tip_positions(q_legs),
            "psi0": np.unwrap(basal_angles(q_legs), axis=0),
            "V": inextensibility_measure(self.scene.mesh, q_legs),
        }
        body = self.body
        if body is not None:
            out["body"] = body
        return out

    def summary(self) -> dict:
        d = self.diagnostics()
        scene = self.scene
        summary = {
            "scene": scene.config.scene.name,
            "n": scene.config.leg.nodes,
            "N": scene.legs,
            "odes": scene.n_positions,
            "t_final": float(self.t[-1]),
            "method": self.method,
            "rtol": self.rtol,
            "atol": self.atol,
            "wall_s": self.stats.wall_s,
            "compile_s": self.compile_s,
            "steps": self.stats.steps,
            "rejected": self.stats.rejected,
            "rejected_by_cause": {"error_test": self.stats.rejected_error, "newton": self.stats.rejected_newton,
                                  "events": self.stats.rejected_event},
            "newton_iterations": self.stats.newton_iterations,
            "newton_failures": self.stats.newton_failures,
            "rhs_evals": self.stats.rhs_evals,
            "jac_evals": self.stats.jac_evals,
            "factorizations": self.stats.factorizations,
            "linear_solves": self.stats.linear_solves,
            "contact_switches": self.stats.contact_switches,
            "max_abs_V": float(np.max(np.abs(d["V"]))),
            "max_local_stretch": max_local_stretch(scene.mesh, d["q_legs"]),
            "tip_final": d["tip"][-1].tolist(),
        }
        if "body" in d:
            body = d["body"]
            distance = float(body[-1, 1] - body[0, 1])
            psi = d["psi0"]
            lags = neighbour_phase_lags(psi)
            summary.update(
                distance_travelled=distance,
                mean_forward_speed=distance / float(self.t[-1] - self.t[0]),
                mean_phase_lag_deg=float(np.mean(lags)) if lags.size else None,
                final_phase_lags_deg=lags[-1].tolist(),
                body_x_range=[float(body[:, 0].min()), float(body[:, 0].max())],
            )
        return summary

    def save(self, out_dir: str | Path) -> Path:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        d = self.diagnostics()
        d.pop("q_legs")
        np.savez_compressed(out / "trajectory.npz", **d, q_legs=self.q_legs)
        (out / "summary.json").write_text(json.dumps(self.summary(), indent=2))
        (out / "config.yaml").write_text(self.scene.config.to_yaml())
        return out


def neighbour_phase_lags(psi: np.ndarray) -> np.ndarray:
    """Phase lag psi_i - psi_{i+1} between neighbouring legs in degrees, wrapped to
    [-180, 180) (the thesis' 90 degree metachronal state gives +90)."""
    lag = np.degrees(psi[..., :-1] - psi[..., 1:])
    return (lag + 180.0) % 360.0 - 180.0


def _output_times(t_final: float, dt_out: float) -> np.ndarray:
    count = int(np.floor(t_final / dt_out + 1e-9))
    times = dt_out * np.arange(count + 1)
    if times[-1] < t_final - 1e-12:
        times = np.append(times, t_final)
    return times


def simulate(
    scene: Scene | SceneConfig | str,
    *,
    t_final: float | None = None,
    dt_out: float | None = None,
    rtol: float | None = None,
    atol: float | None = None,
    method: str | None = None,
    progress: bool = False,
) -> SimulationResult:
    """Integrate a scene over [0, t_final]; values not given come from ``solver.*``."""
    if not isinstance(scene, Scene):
        scene = build_scene(scene)
    solver = scene.config.solver
    overrides = {}
    for key, value in (("t_final", t_final), ("dt_out", dt_out), ("rtol", rtol), ("atol", atol), ("method", method)):
        if value is not None:
            overrides[f"solver.{key}"] = value
    if overrides:
        solver = scene.config.override(overrides).solver  # validates
    times = _output_times(solver.t_final, solver.dt_out)

    if solver.method == "radau":
        warm = RadauSolver(scene.model, scene.inputs, 0.0, scene.y0, rtol=solver.rtol, atol=solver.atol, max_steps=2)
        start = time.perf_counter()
        try:
            warm.advance(1e-9, [])
        except Exception:  # only the compilation matters here
            pass
        compile_s = time.perf_counter() - start
        integrator = RadauSolver(
            scene.model, scene.inputs, 0.0, scene.y0, rtol=solver.rtol, atol=solver.atol, max_steps=solver.max_steps,
            event_tolerance=solver.contact_tolerance,
        )
        if progress and solver.t_final > 2.0:
            from tqdm import tqdm

            with tqdm(total=solver.t_final, unit="s", desc=scene.config.scene.name,
                      bar_format="{l_bar}{bar}| {n:.1f}/{total:.1f} s [{elapsed}]") as bar:
                def update(t: float) -> None:
                    bar.n = t
                    bar.refresh()

                states = [integrator.advance(solver.t_final, times, on_progress=update)]
        else:
            states = [integrator.advance(solver.t_final, times)]
        y = np.concatenate(states)
        stats = integrator.stats
    elif solver.method in SCIPY_METHODS:
        from scipy.integrate import solve_ivp

        model, inputs = scene.model, scene.inputs
        start = time.perf_counter()
        rhs(model, inputs, scene.y0)
        dense_jacobian(model, inputs, scene.y0)
        compile_s = time.perf_counter() - start
        start = time.perf_counter()
        sol = solve_ivp(
            lambda t, y: rhs(model, inputs, y),
            (0.0, solver.t_final),
            scene.y0,
            method=SCIPY_METHODS[solver.method],
            t_eval=times,
            rtol=solver.rtol,
            atol=solver.atol,
            **({} if solver.method in EXPLICIT_METHODS else {"jac": lambda t, y: dense_jacobian(model, inputs, y)}),
        )
        if not sol.success:
            from .solver import SimulationDiverged

            raise SimulationDiverged(f"{solver.method} failed at t = {sol.t[-1]:.6g}: {sol.message}", float(sol.t[-1]), sol.message)
        stats = SolverStats(steps=len(sol.t), rhs_evals=sol.nfev, jac_evals=sol.njev, factorizations=sol.nlu)
        stats.wall_s = time.perf_counter() - start
        stats.steps = -1  # scipy does not report accepted steps
        y = sol.y.T
    else:
        raise ConfigError(f"solver.method: unknown method {solver.method!r}")
    return SimulationResult(scene, times, y, stats, compile_s, solver.method, solver.rtol, solver.atol)
