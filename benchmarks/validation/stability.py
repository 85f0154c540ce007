"""Stability suite: the thesis robot (and the cantilever where it fits) in stiff and
extreme regimes.

    .venv/bin/python -m benchmarks.validation.stability [--t-final 5] [--wall-limit 60] [--only NAME ...]

Every case is one scene (config name + dotted overrides, optionally an initial state /
input / model change made by a ``setup`` function) integrated by the project's Radau IIA
solver over ``--t-final`` s (default 5 s; the 500 s case keeps its own horizon, the
cantilever cases use their config tolerances). Parameter sweeps go decade by decade away
from the thesis value (Table 4.1) in each direction and stop in that direction at the
first run that does not finish (diverged or wall limit).

Each run is bounded:

* integration in chunks (one ``advance`` per chunk; 1 ms at first, doubling up to 0.5 s
  while a chunk takes few steps, halved when one runs out of budget), each call limited by
  a step budget (``max_steps`` raised call by call) sized to take ~2 s, so the wall clock
  is checked at least every few seconds; past ``--wall-limit`` the run stops with status
  ``wall limit``. ``advance`` restarts the step history and the contact set; the next
  chunk starts with the previous chunk's mean step instead of its last (truncated) one,
  which keeps the step count close to a single call's (thesis 5 s: 222 vs 228);
* a total cap of ``--max-steps`` integrator steps (status ``max steps``);
* a failure of the solver must be a :class:`~cilia_gym.solver.SimulationDiverged` with its
  ``time`` and ``cause``; anything else is recorded as ``error`` (a bug).

Recorded per case: status, time reached, wall time of the integration, steps, rejected
steps, Newton failures, contact switches, max |V| (the thesis' global inextensibility
measure, Eq. 3.40, max over legs and samples), max local stretch | |r'| - 1 | and where
along the leg it occurs, max tip penetration into the terrain, max body-corner
penetration, the largest basal rate, contact flips between samples (tips / body corners),
the energy balance error and whether any non-finite value appeared in the returned
states; a failed run also names the offending component (:func:`diagnose`).

Energy balance. ``cilia_gym.energy.mechanical_energy`` is the energy that is conserved
without damping, friction, actuation and the penalty dissipator 2 eta mu. The power of
those non-conservative terms is computed exactly at every sample state as
``P_nc = qdot . (F(y) - F_c(y))``, where ``F`` is the complete generalised force of the
scene (``cilia_gym.system.evaluate``, with the contact set tracked with the solver's
hysteresis) and ``F_c`` the force of the same model with damping, penalty damping mu,
contact friction nu, P-law and given base moments switched off (the mass matrix
rho M + lambda g g^T is the same in both, so it cancels). W_nc(t) is the trapezoidal
integral of P_nc over the samples (every 1 ms, log-spaced from 1e-7 s in the first
millisecond), and the balance error is ``max_t |E(t) - E(0) - W_nc(t)|``, reported relative
to the energy exchanged, ``max |E - E0| + max |T - T0| + int |P_nc| dt`` (T: kinetic
energy). The share W_mu of the penalty dissipator is also reported, and the balance
without it: on the dense output of a loose-tolerance run the penalty rate Vdot carries an
error that 2 eta mu lambda (1.75e8 for Table 4.1) turns into a large spurious P_mu (the
thesis run at rtol 1e-2: W_mu = -1.9e3 J in 5 s; at rtol 1e-4 it is -0.04 J and the
balance closes to 3e-3), so at rtol 1e-2 the balance *without* W_mu is the meaningful one,
while a leg released stretched (the free-vibration cases) really dissipates through mu.
Both numbers contain the integration error of the run and the quadrature error of W_nc,
so they are consistency measures; for a conservative variant W_nc = 0 and the error is
the drift.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Sequence

import numpy as np

from cilia_gym import build_scene
from cilia_gym.energy import mechanical_energy
from cilia_gym.solver import RadauSolver, SimulationDiverged
from cilia_gym.fem import hermite_shape
from cilia_gym.scene import Scene, basal_rates, inextensibility_measure
from cilia_gym.system import contact_gaps, evaluate, free_contacts, rhs, unpack_state

from ..common import RESULTS, command_line, header, log, machine_info, markdown_table

DEFAULT_T_FINAL = 5.0
DEFAULT_WALL_LIMIT = 60.0
DEFAULT_MAX_STEPS = 2_000_000
MAX_CHUNK = 0.5  # s of simulated time per advance() call at most
CALL_SECONDS = 2.0  # target wall time of one advance() call (sets the step budget)
ENERGY_EVERY = 10  # mechanical energy at every 10th sample (it is a Python-level sum)
DOF_NAMES = ("X", "X'", "Y", "Y'")
STRETCH_POINTS = np.linspace(0.0, 1.0, 9)  # per element, as cilia_gym.scene.max_local_stretch
BODY_NAMES = ("X_body", "Y_body", "theta")
FINDINGS_MARKER = "<!-- hand-written findings: kept when the table is regenerated -->"


# --------------------------------------------------------------------------- cases


@dataclass
class Case:
    """One stability run."""

    name: str
    group: str  # sweep key (e.g. "penalty.lambda") or "extreme" / "chattering" / ...
    scene: str = "thesis"
    overrides: dict[str, Any] = field(default_factory=dict)
    setup: Callable[[Scene], Scene] | None = None  # changes y0 / inputs / model
    t_final: float | None = None  # None: the suite's horizon (--t-final)
    value: Any = None  # swept value (for the table)
    direction: str = ""  # "up" / "down" for sweeps (a sweep stops at its first failure)
    sample_dt: float = 1e-3  # spacing of the diagnostic samples [s]
    # as RadauSolver; the moment/shear cases use 1.0 (the env's fast option, its default when the sweep ran)
    velocity_error_time: float = 0.0
    wall_limit: float | None = None  # overrides the suite's limit (expensive sizes)
    note: str = ""


def build_case_scene(case: Case) -> Scene:
    scene = build_scene(case.scene, case.overrides or None)
    if case.setup is not None:
        scene = case.setup(scene)
    return scene


def with_moments(moments: Callable[[int], np.ndarray]) -> Callable[[Scene], Scene]:
    """Setup: given constant base moments (controller off), as the env's moment mode."""

    def setup(scene: Scene) -> Scene:
        model = scene.model._replace(has_base_moment=True)
        inputs = scene.inputs._replace(base_moment=np.ascontiguousarray(moments(scene.legs), dtype=float))
        return dataclasses.replace(scene, model=model, inputs=inputs)

    return setup


def _setup_shear_sign(scene: Scene) -> Scene:
    """Alternate the sign of the (uniform) shear density from leg to leg."""
    signs = np.where(np.arange(scene.legs) % 2 == 0, 1.0, -1.0)
    resultant = np.ascontiguousarray(scene.inputs.shear_resultant * signs[:, None, None])
    return scene.with_inputs(shear_resultant=resultant)


def thesis_value(key: str) -> float:
    return float(build_scene("thesis").config.get(key))


def decades(start: float, stop: float, factor: float = 10.0) -> list[float]:
    """start*factor, start*factor^2, ... up to stop (inclusive), either direction."""
    values = []
    v = start
    up = stop > start
    while True:
        v = v * factor if up else v / factor
        if (up and v > stop * (1 + 1e-9)) or (not up and v < stop * (1 - 1e-9)):
            break
        values.append(float(f"{v:.6g}"))
    return values


def sweep(key: str, up_to: float | None = None, down_to: float | None = None, *, scene: str = "thesis",
          base: dict | None = None, values_up: Sequence[float] | None = None, prefix: str = "") -> list[Case]:
    """Decade-by-decade cases of one parameter, up and down from the scene value."""
    start = float(build_scene(scene, base or None).config.get(key))
    cases = []
    for direction, limit, given in (("up", up_to, values_up), ("down", down_to, None)):
        if limit is None and given is None:
            continue
        values = list(given) if given is not None else decades(start, limit)
        for v in values:
            label = f"{prefix}{key}={v:g}"
            cases.append(Case(label, f"{prefix}{key}", scene, {**(base or {}), key: v}, value=v, direction=direction))
    return cases


def thesis_cases() -> list[Case]:
    """Parameter sweeps of the thesis robot (issue 'Stiff and extreme cases')."""
    cases: list[Case] = [Case("thesis baseline", "baseline", value="Table 4.1")]
    eta, mu = thesis_value("penalty.eta"), thesis_value("penalty.mu")
    cases += sweep("penalty.lambda", up_to=1e10)
    cases += sweep("penalty.eta", values_up=[eta * 10, eta * 100], down_to=eta * 0.1)
    cases += sweep("penalty.mu", values_up=[mu * 10, mu * 100], down_to=mu * 0.1)
    cases += sweep("contact.epsilon", up_to=1e8)
    cases += sweep("contact.nu", up_to=1e7)
    cases += sweep("leg.bending_rigidity", up_to=5e5, down_to=0.05)
    cases += sweep("springs.alpha", up_to=5e6, down_to=5)
    cases += sweep("springs.beta", up_to=5e6, down_to=5)
    cases += sweep("body.mass", up_to=100, down_to=1e-6)
    cases += sweep("controller.kp", up_to=5e6)
    cases += sweep("controller.omega", values_up=[1.0, 2.0, 5.0, 10.0, 20.0])
    return cases


def cantilever_cases() -> list[Case]:
    """The parameters that exist in the clamped cantilever under gravity."""
    cases: list[Case] = [Case("cantilever baseline", "cantilever baseline", "cantilever_gravity")]
    kw = dict(scene="cantilever_gravity", prefix="cantilever ")
    cases += sweep("penalty.lambda", up_to=1e10, **kw)
    cases += sweep("penalty.eta", values_up=[1750.0, 17500.0], down_to=17.5, **kw)
    cases += sweep("penalty.mu", values_up=[500.0, 5000.0], down_to=5.0, **kw)
    cases += sweep("leg.bending_rigidity", up_to=5e5, down_to=0.05, **kw)
    return cases


CONSERVATIVE = {"leg.damping": 0.0, "penalty.mu": 0.0, "contact.nu": 0.0, "controller.mode": "none",
                "solver.rtol": 1e-6, "solver.atol": 1e-9, "robot.initial_state": "metachronal",
                "robot.start_angle": 30.0, "initial.perturbation": 0.05}


def extreme_cases() -> list[Case]:
    alternate = lambda n: np.where(np.arange(n) % 2 == 0, 50.0, -50.0)  # noqa: E731
    straight_horizontal = {"robot.initial_state": "straight", "robot.start_angle": 90.0}
    return [
        Case("initial penetration 10%", "extreme", overrides={"terrain.x": 0.9},
             note="thesis state with terrain.x = 0.9: the three psi = 0 legs start 0.1 m (10% of l) inside"),
        Case("body resting on terrain", "extreme",
             overrides={"terrain.x": 0.2, **straight_horizontal},
             note="terrain at the body corners (X = tau_C = 0.2), legs straight along +Y, P-law on: "
                  "the rotating legs must lift the body"),
        Case("legs up, free fall", "extreme",
             overrides={"robot.initial_state": "straight", "robot.start_angle": 180.0, "controller.mode": "none"},
             note="all legs along -X (away from the terrain), passive: the body falls 0.8 m onto the terrain"),
        Case("legs up, free fall, P-law", "extreme",
             overrides={"robot.initial_state": "straight", "robot.start_angle": 180.0},
             note="as above with the P-law rotating the legs"),
        Case("max moment +50 N m all legs", "extreme", overrides={"controller.mode": "none"},
             setup=with_moments(lambda n: np.full(n, 50.0)), velocity_error_time=1.0,
             note="env max_moment on every leg, constant; velocity-error scaling 1 s as the env"),
        Case("max moment +-50 N m alternating", "extreme", overrides={"controller.mode": "none"},
             setup=with_moments(alternate), velocity_error_time=1.0,
             note="+50/-50 on neighbouring legs; velocity-error scaling 1 s as the env"),
        Case("max moment +50, vet 0", "extreme", overrides={"controller.mode": "none"},
             setup=with_moments(lambda n: np.full(n, 50.0)),
             note="as '+50 all legs' without the velocity-error scaling"),
        Case("max moment +50, local penalty", "extreme", overrides={"controller.mode": "none", "penalty.mode": "local"},
             setup=with_moments(lambda n: np.full(n, 50.0)), velocity_error_time=1.0,
             note="as '+50 all legs' with one inextensibility constraint per element (penalty.mode local)"),
        Case("K_M = 0.05, local penalty", "extreme", overrides={"leg.bending_rigidity": 0.05, "penalty.mode": "local"},
             note="the softest sweep value with one inextensibility constraint per element"),
        Case("cantilever K_M = 0.05, local penalty", "extreme", "cantilever_gravity",
             overrides={"leg.bending_rigidity": 0.05, "penalty.mode": "local"}),
        Case("omega = 20, local penalty", "extreme", overrides={"controller.omega": 20.0, "penalty.mode": "local"}),
        Case("max shear 500 N/m, straight legs", "shear",
             overrides={"controller.mode": "none", "shear.enabled": True, "shear.density": 500.0,
                        **straight_horizontal}, velocity_error_time=1.0,
             note="uniform env max_shear on all nine straight legs (kappa = 0 at t = 0)"),
        Case("max shear +-500 N/m alternating", "shear",
             overrides={"controller.mode": "none", "shear.enabled": True, "shear.density": 500.0,
                        **straight_horizontal}, setup=_setup_shear_sign, velocity_error_time=1.0),
        Case("cantilever shear 500 N/m (straight)", "shear", "internally_driven",
             overrides={"shear.density": 500.0}, note="clamped straight leg, kappa = 0 at t = 0"),
        Case("cantilever shear 500 N/m, undamped", "shear", "internally_driven",
             overrides={"shear.density": 500.0, "leg.damping": 0.0, "penalty.mu": 0.0},
             note="conservative: W_nc = 0, the balance error is the drift"),
        Case("N = 1", "size", overrides={"robot.legs": 1, "robot.initial_state": "metachronal"}),
        Case("N = 64", "size", overrides={"robot.legs": 64, "robot.initial_state": "metachronal"}, wall_limit=180.0,
             note="wall limit 180 s"),
        Case("n = 2", "size", overrides={"leg.nodes": 2}),
        Case("n = 33", "size", overrides={"leg.nodes": 33}, wall_limit=180.0, note="wall limit 180 s"),
        Case("500 s horizon", "horizon", t_final=500.0, sample_dt=1e-2, wall_limit=400.0,
             note="wall limit 400 s; samples every 10 ms"),
        Case("thesis rtol 1e-4", "accuracy", overrides={"solver.rtol": 1e-4, "solver.atol": 1e-4},
             note="the baseline at a tight tolerance: the energy balance (with mu) must close"),
        Case("thesis conservative, no terrain", "conservative", overrides=CONSERVATIVE | {"terrain.enabled": False},
             t_final=0.5,
             note="no damping, friction, actuation or mu, no terrain, legs released from a 0.05 m transverse tip perturbation, rtol 1e-6, 0.5 s: E must be conserved"),
    ]


def chattering_cases() -> list[Case]:
    down = {"leg.clamp_angle": 0.0, "terrain.enabled": True, "terrain.x": 1.0}
    return [
        Case("tip on terrain, hanging (gravity)", "chattering", "cantilever_gravity", overrides=down,
             note="clamped leg hanging along +X, tip exactly on the terrain line (gap 0); gravity stretches it by "
                  "~1e-9 m, inside the 1e-5 m contact hysteresis"),
        Case("tip on terrain, grazing vibration", "chattering", "free_vibration", overrides=down,
             note="undamped clamped leg along +X, tip on the line, 0.01 m transverse release: "
                  "the tip grazes the line twice a period"),
        Case("tip on terrain, grazing, no friction", "chattering", "free_vibration",
             overrides={**down, "contact.nu": 0.0, "penalty.mu": 0.0},
             note="as above, fully conservative"),
        Case("thesis conservative, on terrain", "chattering", overrides=CONSERVATIVE, t_final=0.5,
             note="undamped robot (no damping, friction, mu, actuation) standing on the terrain, 0.05 m perturbation, rtol 1e-6, 0.5 s: "
                  "the tips bounce on the penalty wall"),
        Case("N = 1 robot, tip on terrain", "chattering",
             overrides={"robot.legs": 1, "robot.initial_state": "straight", "controller.mode": "none"},
             note="one passive leg along +X on a free body: tip exactly on the line, body weight on it"),
    ]


def all_cases() -> list[Case]:
    return extreme_cases() + chattering_cases() + thesis_cases() + cantilever_cases()


# --------------------------------------------------------------------------- diagnostics


def conservative_twin(scene: Scene):
    """(model, inputs) without damping (viscous and internal), mu, friction, P-law and given moments, and the
    model without mu only (to split off the penalty dissipator's power)."""
    model = scene.model._replace(damping=0.0, internal_damping=0.0, penalty_mu=0.0, contact_nu=0.0,
                                 has_rate_control=False, has_base_moment=False)
    inputs = scene.inputs._replace(base_moment=np.zeros_like(scene.inputs.base_moment),
                                   rate_gain=np.zeros_like(scene.inputs.rate_gain))
    return model, inputs, scene.model._replace(penalty_mu=0.0)


def nonconservative_power(scene: Scene, twin, y: np.ndarray, mode: np.ndarray | None = None) -> tuple[float, float]:
    """(P_nc, P_mu) [W]: power of all non-conservative terms, qdot . (F(y) - F_c(y)), and
    of the penalty dissipator 2 eta mu alone (see the module docstring). ``mode``: contact
    set as in :func:`cilia_gym.system.evaluate` (default: decided from the state)."""
    model = scene.model
    if mode is None:
        mode = free_contacts(model)
    full = evaluate(model, scene.inputs, y, False, mode)
    cons = evaluate(twin[0], twin[1], y, False, mode)
    _, v_legs, _, body_v = unpack_state(model, y)
    p_nc = float(np.sum((full.leg_force - cons.leg_force) * v_legs) + np.dot(full.body_force - cons.body_force, body_v))
    if model.penalty_mu == 0.0:
        return p_nc, 0.0
    no_mu = evaluate(twin[2], scene.inputs, y, False, mode)
    return p_nc, float(np.sum((full.leg_force - no_mu.leg_force) * v_legs))


def component_name(scene: Scene, index: int) -> str:
    """Name of state entry ``index`` (position or velocity): leg/node/dof or body dof."""
    model = scene.model
    nq = scene.n_positions
    kind = "" if index < nq else "d/dt "
    i = index % nq
    free = scene.mesh.dofs - model.first_dof
    if i < model.legs * free:
        leg, local = divmod(i, free)
        local += model.first_dof
        node, dof = divmod(local, 4)
        return f"{kind}leg {leg + 1} node {node + 1} {DOF_NAMES[dof]}"
    return f"{kind}{BODY_NAMES[i - model.legs * free]}"


def diagnose(scene: Scene, y: np.ndarray) -> str:
    """Where the state is worst: the leg with the largest |V|, the deepest contact and the
    largest acceleration component (for failures)."""
    parts = []
    if not np.all(np.isfinite(y)):
        bad = np.flatnonzero(~np.isfinite(y))
        return "non-finite state at " + ", ".join(component_name(scene, int(i)) for i in bad[:3])
    q_legs = scene.legs_state(y)[0]
    V = inextensibility_measure(scene.mesh, q_legs)
    worst = int(np.argmax(np.abs(V)))
    parts.append(f"max |V| leg {worst + 1} ({V[worst]:.2g})")
    gaps = contact_gaps(scene.model, y)
    if scene.model.has_tip_contact and gaps.max() > 0:
        c = int(np.argmax(gaps))
        where = f"leg {c + 1} tip" if c < scene.legs else f"body corner P{c - scene.legs + 1}"
        parts.append(f"deepest contact {where} ({gaps[c]:.2g} m)")
    with np.errstate(all="ignore"):
        f = rhs(scene.model, scene.inputs, np.ascontiguousarray(y))
    nq = scene.n_positions
    if not np.all(np.isfinite(f)):
        bad = np.flatnonzero(~np.isfinite(f))
        parts.append("non-finite rhs at " + component_name(scene, int(bad[0])))
    else:
        a = np.abs(f[nq:])
        i = int(np.argmax(a))
        parts.append(f"largest acceleration {component_name(scene, i)} ({a[i]:.2g})")
    return "; ".join(parts)


@dataclass
class Tracker:
    """Running maxima and the energy balance over the sample states of a run."""

    scene: Scene
    twin: Any
    max_V: float = 0.0
    max_stretch: float = 0.0
    max_tip_depth: float = 0.0
    max_body_depth: float = 0.0
    stretch_at: tuple[int, float] | None = None  # (leg, arclength s) of the max stretch
    max_basal_rate: float = 0.0  # max |psidot(0)| over legs [rad/s]
    tip_flips: int = 0  # contact on/off changes between consecutive samples (sign of the gap)
    corner_flips: int = 0  # the same for the body corners P1, P2
    last_flags: np.ndarray | None = None
    non_finite: bool = False
    samples: int = 0
    gaps_in_samples: int = 0  # output intervals lost to step-budget interruptions
    e0: float = math.nan
    work: float = 0.0  # W_nc(t), all non-conservative terms
    work_mu: float = 0.0  # the penalty dissipator's share of W_nc
    abs_work: float = 0.0
    abs_work_mu: float = 0.0
    max_drift: float = 0.0
    t0_kinetic: float = math.nan
    max_kinetic_change: float = 0.0  # max |T - T0|: energy that changed form (conservative scale)
    max_balance: float = 0.0  # max |E - E0 - W_nc|
    max_balance_no_mu: float = 0.0  # max |E - E0 - (W_nc - W_mu)|
    last_t: float = math.nan
    last_p: tuple[float, float] = (math.nan, math.nan)
    since_energy: int = 0
    event_tolerance: float = 1e-5  # the solver's: a contact switches once its gap passes it
    mode: np.ndarray | None = None  # contact set as the solver holds it (hysteresis on the gaps)

    def __post_init__(self) -> None:
        mesh = self.scene.mesh
        self.slopes = hermite_shape(STRETCH_POINTS, mesh.element_length)[1]  # (9, 4), as max_local_stretch
        self.mesh_x, self.mesh_y = mesh.x_dofs, mesh.y_dofs

    def contact_mode(self, y: np.ndarray) -> np.ndarray:
        """The contact set with the solver's hysteresis: a held contact switches only when
        its gap is beyond the event tolerance on the other side, so a tip resting within
        that band keeps its state (deciding from the sign of the gap would charge friction
        the integrated solution never had). Advance calls restart from the sign of the gaps,
        as the solver does."""
        gaps = contact_gaps(self.scene.model, y)
        if self.mode is None:
            self.mode = (gaps >= 0.0).astype(np.int8)  # as contact_flags()
        else:
            self.mode[(self.mode == 1) & (gaps < -self.event_tolerance)] = 0
            self.mode[(self.mode == 0) & (gaps > self.event_tolerance)] = 1
            self.mode[gaps == -1.0] = 0  # a contact candidate the model does not have
        return self.mode

    def add(self, t: float, y: np.ndarray, *, force_energy: bool = False) -> None:
        if not np.all(np.isfinite(y)):
            self.non_finite = True
            return
        scene = self.scene
        q_legs, v_legs, _, _ = scene.legs_state(y)
        rate = np.abs(basal_rates(q_legs, v_legs))
        self.max_basal_rate = max(self.max_basal_rate, float(rate.max()))
        self.max_V = max(self.max_V, float(np.max(np.abs(inextensibility_measure(scene.mesh, q_legs)))))
        stretch = np.abs(np.hypot(q_legs[:, self.mesh_x] @ self.slopes.T, q_legs[:, self.mesh_y] @ self.slopes.T) - 1.0)
        worst = int(np.argmax(stretch))
        if stretch.flat[worst] > self.max_stretch:
            self.max_stretch = float(stretch.flat[worst])
            leg, element, point = np.unravel_index(worst, stretch.shape)
            self.stretch_at = (int(leg) + 1, float((element + STRETCH_POINTS[point]) * scene.mesh.element_length))
        if scene.model.has_tip_contact:
            gaps = contact_gaps(scene.model, y)
            self.max_tip_depth = max(self.max_tip_depth, float(gaps[: scene.legs].max()))
            self.max_body_depth = max(self.max_body_depth, float(gaps[scene.legs:].max()))
            flags = gaps >= 0.0
            if self.last_flags is not None:
                changed = flags != self.last_flags
                self.tip_flips += int(changed[: scene.legs].sum())
                self.corner_flips += int(changed[scene.legs:].sum())
            self.last_flags = flags
        p = nonconservative_power(scene, self.twin, y, self.contact_mode(y))
        if self.samples:
            dt = t - self.last_t
            self.work += 0.5 * (p[0] + self.last_p[0]) * dt
            self.work_mu += 0.5 * (p[1] + self.last_p[1]) * dt
            self.abs_work += 0.5 * (abs(p[0]) + abs(self.last_p[0])) * dt
            self.abs_work_mu += 0.5 * (abs(p[1]) + abs(self.last_p[1])) * dt
        self.last_t, self.last_p = t, p
        if self.samples == 0 or force_energy or self.since_energy + 1 >= ENERGY_EVERY:
            e = mechanical_energy(scene, y)
            at_rest = y.copy()
            at_rest[scene.n_positions:] = 0.0
            kinetic = e - mechanical_energy(scene, at_rest)
            if self.samples == 0:
                self.e0, self.t0_kinetic = e, kinetic
            self.max_kinetic_change = max(self.max_kinetic_change, abs(kinetic - self.t0_kinetic))
            self.max_drift = max(self.max_drift, abs(e - self.e0))
            self.max_balance = max(self.max_balance, abs(e - self.e0 - self.work))
            self.max_balance_no_mu = max(self.max_balance_no_mu, abs(e - self.e0 - self.work + self.work_mu))
            self.since_energy = 0
        else:
            self.since_energy += 1
        self.samples += 1

    def energy_scale(self, abs_work: float) -> float:
        """max |E - E0| + max |T - T0| + int |P| dt: energy exchanged during the run."""
        return self.max_drift + self.max_kinetic_change + abs_work

    def energy_rel(self) -> float:
        scale = self.energy_scale(self.abs_work)
        return self.max_balance / scale if scale > 0 else 0.0

    def energy_rel_no_mu(self) -> float:
        scale = self.energy_scale(max(self.abs_work - self.abs_work_mu, 0.0))
        return self.max_balance_no_mu / scale if scale > 0 else 0.0


# --------------------------------------------------------------------------- running


def run_case(case: Case, *, t_final: float = DEFAULT_T_FINAL, wall_limit: float = DEFAULT_WALL_LIMIT,
             max_steps: int = DEFAULT_MAX_STEPS, scene: Scene | None = None) -> dict:
    """Integrate one case with bounded wall time; return its record (a flat dict)."""
    horizon = case.t_final if case.t_final is not None else t_final
    wall_limit = case.wall_limit if case.wall_limit is not None else wall_limit
    record: dict[str, Any] = {"name": case.name, "group": case.group, "value": case.value, "t_final": horizon}
    start = time.perf_counter()
    try:
        scene = scene if scene is not None else build_case_scene(case)
    except Exception as exc:  # noqa: BLE001 - a config that cannot be built is reported
        record.update(status="error", cause=f"{type(exc).__name__}: {exc}", t_reached=0.0)
        return record
    cfg = scene.config.solver
    record.update(rtol=cfg.rtol, atol=cfg.atol, odes=scene.n_positions)
    solver = RadauSolver(scene.model, scene.inputs, 0.0, scene.y0, rtol=cfg.rtol, atol=cfg.atol,
                         max_steps=max_steps, velocity_error_time=case.velocity_error_time)
    tolerance = getattr(cfg, "contact_tolerance", None)  # solver.contact_tolerance, as simulate() uses it
    if tolerance is not None:
        solver.event_tolerance = float(tolerance)
    record["contact_tolerance"] = solver.event_tolerance
    tracker = Tracker(scene, conservative_twin(scene), event_tolerance=solver.event_tolerance)
    tracker.add(0.0, scene.y0, force_energy=True)
    dt_s = case.sample_dt
    grid_index = 1  # next sample index k (time k * dt_s)
    chunk = min(1e-3, horizon)  # grows x2 per quick chunk up to MAX_CHUNK
    budget = 200  # steps per advance() call; adapted to take ~CALL_SECONDS
    status, cause, message = "finished", "", ""
    while solver.t < horizon - 1e-12:
        if time.perf_counter() - start > wall_limit:
            status, cause = "wall limit", f"wall limit at t = {solver.t:.4g} s"
            break
        t_end = min(horizon, solver.t + chunk)
        if horizon - t_end < 1e-9:
            t_end = horizon
        k_end = int(math.floor(t_end / dt_s + 1e-9))
        times = dt_s * np.arange(grid_index, k_end + 1)
        times = times[(times > solver.t) & (times < t_end - 1e-12)]
        times = np.append(times, t_end)  # the grid point at t_end (up to round-off) or the horizon
        if solver.t == 0.0:  # resolve the fast start-up transients (penalty, P-law) in W_nc
            early = np.geomspace(1e-7, min(dt_s, t_end), 31)[:-1]
            times = np.union1d(early[early < t_end], times)
        steps_before, t_before = solver.stats.steps, solver.t
        solver.max_steps = min(max_steps, steps_before + budget)
        tracker.mode = None  # advance() restarts the contact set from the signs of the gaps
        call_start = time.perf_counter()
        try:
            out = solver.advance(t_end, times)
        except SimulationDiverged as exc:
            call_wall = time.perf_counter() - call_start
            if exc.cause == "max steps" and solver.stats.steps < max_steps:
                # step budget of this call used up: keep going, with a shorter chunk
                tracker.gaps_in_samples += 1
                tracker.add(solver.t, solver.y, force_energy=True)
                grid_index = int(math.floor(solver.t / dt_s + 1e-9)) + 1
                chunk = max(1e-4, chunk / 2)
                budget = _next_budget(budget, solver.stats.steps - steps_before, call_wall)
                continue
            status, cause, message = "diverged", f"{exc.cause} at t = {exc.time:.6g} s", str(exc)
            record["offending"] = diagnose(scene, solver.y)
            record["failure_time"] = exc.time
            record["failure_cause"] = exc.cause
            if not np.all(np.isfinite(solver.y)):
                tracker.non_finite = True
            break
        except Exception as exc:  # noqa: BLE001 - an untyped failure is itself a finding
            status, cause, message = "error", f"{type(exc).__name__}: {exc}", str(exc)
            break
        call_wall = time.perf_counter() - call_start
        if not np.all(np.isfinite(out)):
            tracker.non_finite = True
        for t, y in zip(times, out):
            tracker.add(float(t), y, force_energy=(t == times[-1]))
        grid_index = k_end + 1
        steps = solver.stats.steps - steps_before
        # start the next chunk with the chunk's mean step, not the step truncated to t_end
        if steps > 0:
            solver.h_abs = max(solver.h_abs, (t_end - t_before) / steps)
        if steps < budget // 4:
            chunk = min(MAX_CHUNK, chunk * 2)
        budget = _next_budget(budget, steps, call_wall)
    s = solver.stats
    record.update(
        status=status, cause=cause, message=message, t_reached=float(solver.t),
        wall_s=s.wall_s, total_s=time.perf_counter() - start,
        steps=s.steps, rejected=s.rejected, newton_failures=s.newton_failures, jac_evals=s.jac_evals,
        contact_switches=s.contact_switches, rhs_evals=s.rhs_evals,
        max_abs_V=tracker.max_V, max_stretch=tracker.max_stretch,
        max_tip_penetration=tracker.max_tip_depth if scene.model.has_tip_contact else None,
        final_tip_penetration=(float(max(contact_gaps(scene.model, solver.y)[: scene.legs].max(), 0.0))
                               if scene.model.has_tip_contact else None),
        max_body_penetration=tracker.max_body_depth if scene.model.has_body_contact else None,
        stretch_leg=tracker.stretch_at[0] if tracker.stretch_at else None,
        stretch_s=tracker.stretch_at[1] if tracker.stretch_at else None,
        max_basal_rate=tracker.max_basal_rate, tip_flips=tracker.tip_flips, corner_flips=tracker.corner_flips,
        energy_error=tracker.max_balance, energy_error_rel=tracker.energy_rel(), energy_drift=tracker.max_drift,
        energy_error_no_mu=tracker.max_balance_no_mu, energy_error_rel_no_mu=tracker.energy_rel_no_mu(),
        energy_scale=tracker.energy_scale(tracker.abs_work), kinetic_change=tracker.max_kinetic_change,
        work_nc=tracker.work, work_mu=tracker.work_mu, abs_work_nc=tracker.abs_work, samples=tracker.samples,
        sample_gaps=tracker.gaps_in_samples, non_finite=tracker.non_finite, final_state_finite=bool(np.all(np.isfinite(solver.y))),
        note=case.note,
    )
    return record


def _next_budget(budget: int, steps: int, wall: float) -> int:
    if steps <= 0 or wall <= 0:
        return budget
    per_step = wall / steps
    return int(min(50_000, max(50, CALL_SECONDS / per_step)))


def warm_up() -> float:
    """Compile (or load) the kernels once, outside every timing: the thesis scene, a
    one-leg and a one-element scene (array layouts of such meshes can differ, and a new
    numba signature compiles inside a case's wall limit otherwise)."""
    start = time.perf_counter()
    for name, overrides in (("thesis", None), ("thesis", {"robot.legs": 1, "robot.initial_state": "metachronal"}),
                            ("thesis", {"leg.nodes": 2})):
        scene = build_scene(name, overrides)
        solver = RadauSolver(scene.model, scene.inputs, 0.0, scene.y0, rtol=1e-2, atol=1e-2)
        solver.advance(0.01, [0.005, 0.01])
        nonconservative_power(scene, conservative_twin(scene), scene.y0)
        diagnose(scene, scene.y0)
    return time.perf_counter() - start


# --------------------------------------------------------------------------- reporting

COLUMNS = [
    ("name", "case"), ("status_text", "status"), ("wall_s", "wall s"), ("steps", "steps"), ("rejected", "rej."),
    ("max_abs_V", "max abs V"), ("max_stretch", "max stretch"), ("stretch_s", "at s m"), ("max_tip_penetration", "max tip pen. m"),
    ("max_body_penetration", "max body pen. m"), ("energy_error_rel", "E bal. rel."),
    ("energy_error_rel_no_mu", "excl. mu"), ("work_mu", "W_mu J"),
    ("max_basal_rate", "max psi' rad/s"), ("contact_switches", "switches"), ("flips_text", "sampled flips tip/corner"),
    ("nan_text", "NaN"),
]


def _status_text(r: dict) -> str:
    if r["status"] == "finished":
        return f"finished ({r['t_final']:g} s)"
    if r["status"] == "skipped":
        return "skipped (sweep stopped)"
    return r.get("cause") or r["status"]


def table(records: Sequence[dict]) -> list[str]:
    rows = []
    for r in records:
        row = dict(r)
        row["status_text"] = _status_text(r)
        row["nan_text"] = "NaN!" if r.get("non_finite") else "none"
        if r.get("tip_flips") is not None:
            row["flips_text"] = f"{r['tip_flips']}/{r['corner_flips']}"
        if r.get("sample_gaps"):
            for key in ("energy_error_rel", "energy_error_rel_no_mu"):
                row[key] = f"{r[key]:.3g}*"
        rows.append(row)
    return markdown_table(rows, COLUMNS)


def failures_section(records: Sequence[dict]) -> list[str]:
    lines = []
    for r in records:
        if r["status"] in ("diverged", "error", "wall limit"):
            where = f" — {r['offending']}" if r.get("offending") else ""
            lines.append(f"- **{r['name']}**: {r['cause']}{where}")
    return lines


def run_suite(cases: Sequence[Case], *, t_final: float, wall_limit: float, max_steps: int,
              stop_sweeps: bool = True) -> list[dict]:
    """Run the cases in order; a sweep direction stops after its first unfinished run."""
    records = []
    stopped: set[tuple[str, str]] = set()
    for case in cases:
        key = (case.group, case.direction)
        if case.direction and stop_sweeps and key in stopped:
            records.append({"name": case.name, "group": case.group, "value": case.value, "status": "skipped",
                            "t_final": case.t_final or t_final})
            log(f"{case.name:45s} skipped (sweep stopped)")
            continue
        r = run_case(case, t_final=t_final, wall_limit=wall_limit, max_steps=max_steps)
        records.append(r)
        if r["status"] != "finished" and case.direction:
            stopped.add(key)
        log(f"{case.name:45s} {_status_text(r):38s} wall {r.get('wall_s', 0):7.2f} s  steps {r.get('steps', 0):7d}"
            f"  |V| {r.get('max_abs_V', 0):.2e}  stretch {r.get('max_stretch', 0):.2e}"
            f"  E rel {r.get('energy_error_rel', 0):.2e}" + ("  NON-FINITE" if r.get("non_finite") else ""))
    return records


def main(argv: Sequence[str] | None = None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--t-final", type=float, default=DEFAULT_T_FINAL, help="horizon of each case [s]")
    parser.add_argument("--wall-limit", type=float, default=DEFAULT_WALL_LIMIT, help="wall-time limit per case [s]")
    parser.add_argument("--max-steps", type=int, default=DEFAULT_MAX_STEPS, help="integrator step cap per case")
    parser.add_argument("--only", nargs="*", default=None, help="run only cases whose name contains one of these")
    parser.add_argument("--out", default=None,
                        help="markdown result file (default: benchmarks/results/stability.md for the full suite, "
                             "nothing with --only)")
    parser.add_argument("--json", default=None, help="also write all records as JSON to this path")
    args = parser.parse_args(argv)
    info = machine_info()
    compile_s = warm_up()
    log(f"kernels ready in {compile_s:.1f} s")
    cases = all_cases()
    if args.only:
        cases = [c for c in cases if any(s in c.name for s in args.only)]
    records = run_suite(cases, t_final=args.t_final, wall_limit=args.wall_limit, max_steps=args.max_steps)
    lines = header("Stability suite (stiff and extreme cases)", info, command_line())
    lines += [
        f"Horizon {args.t_final:g} s per case (500 s case: 500 s), wall limit {args.wall_limit:g} s and "
        f"{args.max_steps} steps per case; tolerances from each scene's config (thesis: rtol = atol = 1e-2). "
        f"Kernel compile/load before the runs: {compile_s:.1f} s (not in the wall times). A sweep direction "
        "stops after its first run that does not finish. `max abs V`: thesis measure int(|r'|^2 - 1) ds, "
        "max over legs and samples (1 ms); `max stretch`: max | |r'| - 1 | (9 points per element), `at s`: where along the leg (s = 0: base); penetrations "
        "are depths into the terrain (tips; body corners P1/P2); `E bal. rel.`: max |E - E0 - W_nc| over the "
        "energy exchanged (max |E - E0| + max |T - T0| + int |P_nc| dt); `excl. mu`: the same without the "
        "penalty dissipator's work `W_mu`, which the dense output of a loose-tolerance run overestimates "
        "(module docstring); `*`: some output samples lost to step-budget interruptions. `switches`: contact "
        "switches counted by the solver (switches at the restart of each advance() chunk are not counted); `sampled flips`: on/off changes of "
        "the contact sign between consecutive 1 ms samples, leg tips / body corners (shows where the switches are). "
        "`max psi'`: largest basal angular rate of any leg. "
        "`NaN`: a non-finite value in any returned state.",
        "",
    ]
    lines += table(records)
    fails = failures_section(records)
    if fails:
        lines += ["", "## Runs that did not finish", ""] + fails
    notes = [f"- **{r['name']}**: {r['note']}" for r in records if r.get("note")]
    if notes:
        lines += ["", "## Case notes", ""] + notes
    text = "\n".join(lines) + "\n"
    print(text)
    out = args.out if args.out is not None else (None if args.only else RESULTS / "stability.md")
    if out:
        path = Path(out)
        previous = path.read_text() if path.exists() else ""
        if FINDINGS_MARKER in previous:  # keep the hand-written analysis below the table
            text += "\n" + previous[previous.index(FINDINGS_MARKER):]
        path.write_text(text)
    if args.json:
        Path(args.json).write_text(json.dumps(records, indent=1, default=str))


if __name__ == "__main__":
    main()
