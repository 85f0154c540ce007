"""Gait metrics of one CiliaBot episode, as pure functions of recorded arrays.

Phase lags are the env's ``info["phase_lags_deg"]``: one value per neighbouring leg pair
(N - 1 of them), the thesis' metachronal state has a uniform +90 degree lag.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

#: |distance| below which the cost of transport is reported as infinite [m].
MIN_DISTANCE = 1e-9
#: net basal rate over :data:`TURNING_WINDOW` below which a leg counts as not turning
#: [rad/s]: a fifth of the thesis controller's omega = 0.5 rad/s
MIN_TURNING_RATE = 0.1
#: the window of that net rate [s]: long enough that jitter about a fixed angle (random
#: rate targets or shear) nets out, short against the thesis gait's period 2 pi / omega
TURNING_WINDOW = 2.0


def _mean_resultant(angles_rad: np.ndarray, axis=None) -> np.ndarray:
    """Mean of exp(i angle) over ``axis`` (complex)."""
    return np.mean(np.exp(1j * angles_rad), axis=axis)


def circular_mean_deg(angles_deg: ArrayLike) -> float:
    """Circular mean of angles in degrees, in (-180, 180]: arg(mean exp(i angle)).

    Unlike the arithmetic mean it is right across the wrap: 179 and -179 average to 180.
    """
    angles = np.radians(np.asarray(angles_deg, dtype=float))
    return float(np.degrees(np.angle(_mean_resultant(angles))))


def circular_spread_deg(angles_deg: ArrayLike) -> float:
    """Circular standard deviation sqrt(-2 ln R) in degrees, R = |mean exp(i angle)|.

    0 for identical angles; close to the ordinary standard deviation for a narrow spread;
    infinite when R = 0 (angles spread evenly round the circle).
    """
    angles = np.radians(np.asarray(angles_deg, dtype=float))
    resultant = float(np.abs(_mean_resultant(angles)))
    if resultant <= 0.0:
        return float("inf")
    return float(np.degrees(np.sqrt(-2.0 * np.log(min(resultant, 1.0)))))


def metachronal_order(phase_lags_rad: ArrayLike) -> float:
    """Metachronal order parameter of lags ``(T, N-1)`` [rad], in [0, 1].

    At each time t, with the N-1 neighbour lags lag_tk and their circular mean
    mbar_t = arg(mean_k exp(i lag_tk)), the order is
    r_t = |mean_k exp(i (lag_tk - mbar_t))|, which equals |mean_k exp(i lag_tk)| (the
    mean resultant length across legs); the result is the time mean of r_t.
    1 means all neighbour pairs share one lag at every instant (a uniform metachronal
    wave; the common lag may still change in time); for independent uniformly random
    lags it is about sqrt(pi / (4 (N-1))), 0.31 for 9 legs.
    """
    lags = np.asarray(phase_lags_rad, dtype=float)
    if lags.ndim != 2 or lags.shape[0] == 0 or lags.shape[1] == 0:
        raise ValueError(f"phase_lags_rad: expected a non-empty (T, N-1) array, got shape {lags.shape}")
    return float(np.mean(np.abs(_mean_resultant(lags, axis=1))))


def wave_order(time: ArrayLike, basal_angles_rad: ArrayLike, min_rate: float = MIN_TURNING_RATE,
               window: float = TURNING_WINDOW) -> dict[str, float]:
    """How steady a travelling wave of turning legs the robot forms, from basal angles
    ``(T+1, N)`` [rad] at the instants ``time`` ``(T+1,)`` [s].

    A leg turns over a step when its net rate over the ``window`` seconds centred on that
    step (shortened at the episode's ends) exceeds ``min_rate``: a net rate, so that legs
    that jitter about fixed angles, as under random rate targets or random shear, do not
    count. For each neighbour pair k, z_k = (1/T) sum over the steps where both legs turn
    of exp(i lag_tk); the wave order is |mean_k z_k|, the wave lag arg(mean_k z_k). It is 1
    for a steady wave of all legs turning with one common lag; 0 for a robot at rest or
    jittering, however its legs are placed (the old :func:`metachronal_order` scores a
    standing robot by its initial lags); about 1/sqrt(T (N-1)) for legs turning at random.
    A synchronous gait is a wave of lag 0, so read the order with the lag. Also returns the
    fraction of leg-steps that turn.

    The lag is that of the basal angles, so this measures waves of rotating legs (the
    thesis' gait); legs that swing to and fro with a phase lag (a cilium's beat) net no
    rotation and score 0.
    """
    time = np.asarray(time, dtype=float)
    psi = np.unwrap(np.asarray(basal_angles_rad, dtype=float), axis=0)
    if psi.ndim != 2 or psi.shape[0] < 2 or psi.shape[1] < 2 or time.shape != (psi.shape[0],):
        raise ValueError(f"wave_order: expected (T+1, N) basal angles with T >= 1, N >= 2 and (T+1,) times, "
                         f"got {psi.shape} and {time.shape}")
    if not (window >= 0.0 and min_rate >= 0.0):
        raise ValueError(f"wave_order: expected window >= 0 and min_rate >= 0, got {window} and {min_rate}")
    steps = psi.shape[0] - 1
    middle = 0.5 * (time[:-1] + time[1:])
    first = np.clip(np.searchsorted(time, middle - 0.5 * window, side="right") - 1, 0, steps - 1)
    last = np.clip(np.searchsorted(time, middle + 0.5 * window, side="left"), 1, steps)
    first = np.minimum(first, np.arange(steps))  # the window holds at least its own step
    last = np.maximum(last, np.arange(1, steps + 1))
    net_rate = (psi[last] - psi[first]) / (time[last] - time[first])[:, None]
    turning = np.abs(net_rate) > min_rate
    both = turning[:, :-1] & turning[:, 1:]
    lag = psi[1:, :-1] - psi[1:, 1:]
    per_pair = np.sum(np.where(both, np.exp(1j * lag), 0.0), axis=0) / steps
    resultant = np.mean(per_pair)
    order = float(np.abs(resultant))
    return {"wave_order": order, "wave_lag_deg": float(np.degrees(np.angle(resultant))) if order > 0 else float("nan"),
            "turning_fraction": float(np.mean(turning))}


def leg_turns(basal_angles_rad: ArrayLike) -> np.ndarray:
    """Net rotation of each leg over an episode in turns, from basal angles ``(T+1, N)`` [rad]
    sampled densely enough that no leg turns by pi between samples: (last - first) of the
    unwrapped angle / 2 pi. Negative is the thesis gait's sense (Eq. 3.21 drives psi_i at
    -omega); a leg that swings to and fro nets about 0.

    It tells the legs that carry a gait from those that only jiggle: a passive leg gets no
    moment about its base from the basal springs, whose forces act at the base point
    (Eqs. 3.17-3.20), so it turns only as its base moves and its tip meets the terrain.
    """
    psi = np.unwrap(np.asarray(basal_angles_rad, dtype=float), axis=0)
    if psi.ndim != 2 or psi.shape[0] < 2:
        raise ValueError(f"leg_turns: expected (T+1, N) basal angles with T >= 1, got {psi.shape}")
    return (psi[-1] - psi[0]) / (2.0 * np.pi)


def robot_weight(config) -> float:
    """Total weight (body mass + N legs of density * length) * g of a SceneConfig [N]."""
    mass = config.body.mass + config.robot.legs * config.leg.density * config.leg.length
    return float(mass * config.gravity.g)


def cost_of_transport(work: float, weight: float, distance: float) -> float:
    """Dimensionless cost of transport work / (weight |distance|).

    ``work`` [J] is the actuation work, ``weight`` [N] the robot's total weight, ``distance``
    [m] the net displacement; ``inf`` when |distance| < :data:`MIN_DISTANCE`.
    """
    if not weight > 0:
        raise ValueError(f"weight: expected > 0, got {weight}")
    if abs(distance) < MIN_DISTANCE:
        return float("inf")
    return float(work / (weight * abs(distance)))


def episode_metrics(
    time: ArrayLike,
    y_position: ArrayLike,
    step_work: ArrayLike,
    phase_lags_deg: ArrayLike,
    weight: float,
    ended_early: bool,
    basal_angles: ArrayLike | None = None,
) -> dict[str, float]:
    """Summary metrics of one episode.

    Args:
        time: (T+1,) simulation time at reset and after each of the T steps [s].
        y_position: (T+1,) body Y (the walking direction) at the same instants [m].
        step_work: (T,) actuation work of each step [J].
        phase_lags_deg: (T, N-1) neighbour phase lags after each step [deg].
        weight: total robot weight for the cost of transport [N].
        ended_early: whether the episode ended before its time limit.
        basal_angles: (T+1, N) basal angles at the same instants as ``time`` [rad]; with
            them the result also has :func:`wave_order`'s entries.

    Returns:
        ``forward_speed`` (distance / episode length) [m/s], ``distance`` [m],
        ``actuation_work`` [J], ``cost_of_transport`` [-], ``mean_lag_deg`` and
        ``lag_spread_deg`` (circular mean and spread over all steps and leg pairs),
        ``metachronal_order`` [-], ``ended_early`` (0 or 1), ``episode_seconds`` [s].
    """
    time, y_position = np.asarray(time, dtype=float), np.asarray(y_position, dtype=float)
    step_work, lags = np.asarray(step_work, dtype=float), np.asarray(phase_lags_deg, dtype=float)
    steps = len(step_work)
    if steps == 0 or time.shape != (steps + 1,) or y_position.shape != (steps + 1,) or len(lags) != steps:
        raise ValueError(f"episode_metrics: expected T >= 1 steps with time, y_position of length T+1 and "
                         f"phase_lags_deg of length T; got {time.shape}, {y_position.shape}, "
                         f"{step_work.shape}, {lags.shape}")
    duration = float(time[-1] - time[0])
    distance = float(y_position[-1] - y_position[0])
    work = float(np.sum(step_work))
    return {
        "forward_speed": distance / duration,
        "distance": distance,
        "actuation_work": work,
        "cost_of_transport": cost_of_transport(work, weight, distance),
        "mean_lag_deg": circular_mean_deg(lags),
        "lag_spread_deg": circular_spread_deg(lags),
        "metachronal_order": metachronal_order(np.radians(lags)),
        "ended_early": float(bool(ended_early)),
        "episode_seconds": duration,
        **(wave_order(time, basal_angles) if basal_angles is not None else {}),
    }
