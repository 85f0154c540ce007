"""agents/metrics.py: the gait metrics on synthetic phase histories and known episodes."""


import numpy as np
import pytest

from agents import metrics


def test_uniform_90_degree_lag_is_perfect_order():
    lags = np.full((50, 8), 90.0)
    assert metrics.metachronal_order(np.radians(lags)) == pytest.approx(1.0, abs=1e-12)
    assert metrics.circular_mean_deg(lags) == pytest.approx(90.0, abs=1e-9)
    assert metrics.circular_spread_deg(lags) == pytest.approx(0.0, abs=1e-5)


def test_random_lags_are_disordered_and_spread_matches_a_known_std():
    rng = np.random.default_rng(0)
    uniform = rng.uniform(-np.pi, np.pi, size=(2000, 8))
    assert 0.2 < metrics.metachronal_order(uniform) < 0.45  # sqrt(pi / 32) = 0.31 expected
    narrow = rng.normal(90.0, 5.0, size=20000)
    assert metrics.circular_spread_deg(narrow) == pytest.approx(5.0, rel=0.05)


def test_circular_mean_across_the_wrap():
    assert abs(metrics.circular_mean_deg([179.0, -179.0])) == pytest.approx(180.0, abs=1e-9)
    assert metrics.circular_mean_deg([-170.0, 170.0, 180.0]) == pytest.approx(180.0, abs=1e-9)
    assert metrics.circular_mean_deg([350.0, 10.0]) == pytest.approx(0.0, abs=1e-9)
    assert metrics.circular_spread_deg([179.0, -179.0]) == pytest.approx(1.0, abs=1e-3)


def synthetic_angles(kind, steps=400, legs=9, dt=0.05):
    time = dt * np.arange(steps + 1)
    rng = np.random.default_rng(0)
    start = -np.radians(90.0) * np.arange(legs)  # the thesis' 90 degree lags
    if kind == "rest":
        return time, np.tile(start, (steps + 1, 1))
    if kind == "synchronous":
        return time, -0.5 * time[:, None] + np.zeros(legs)
    if kind == "wave":
        return time, start - 0.5 * time[:, None]
    if kind == "jitter":  # fast small oscillations about the initial angles: up to 1.6 rad/s, no net turning
        return time, start + 0.05 * np.sin(2.0 * np.pi * 5.0 * time[:, None] + rng.uniform(0.0, 6.3, legs))
    return time, start + np.cumsum(rng.normal(0.0, 1.0, (steps + 1, legs)), axis=0)  # random motion


@pytest.mark.parametrize("kind, low, high, lag", [
    ("rest", 0.0, 0.0, None), ("jitter", 0.0, 0.0, None), ("synchronous", 0.999, 1.0, 0.0), ("wave", 0.999, 1.0, 90.0),
    ("random", 0.0, 0.05, None),
])
def test_wave_order_tells_a_travelling_wave_from_rest_synchrony_and_noise(kind, low, high, lag):
    time, angles = synthetic_angles(kind)
    result = metrics.wave_order(time, angles)
    assert low <= result["wave_order"] <= high
    if lag is not None:
        assert result["wave_lag_deg"] == pytest.approx(lag, abs=1e-6)
    assert result["turning_fraction"] == (0.0 if kind in ("rest", "jitter") else pytest.approx(1.0, abs=0.05))
    # the old order parameter scores the standing or jittering robot as a near-perfect wave
    if kind in ("rest", "jitter"):
        lags = np.degrees(angles[1:, :-1] - angles[1:, 1:])
        assert metrics.metachronal_order(np.radians(lags)) > 0.99


def test_wave_order_needs_its_window_to_ignore_jitter():
    time, angles = synthetic_angles("jitter")
    instantaneous = metrics.wave_order(time, angles, window=0.0)  # the rate over each step alone
    assert instantaneous["turning_fraction"] > 0.5 and instantaneous["wave_order"] > 0.5
    short_time, short_angles = synthetic_angles("wave", steps=10)  # an episode shorter than the window
    assert metrics.wave_order(short_time, short_angles)["wave_order"] == pytest.approx(1.0)
    with pytest.raises(ValueError, match="window"):
        metrics.wave_order(time, angles, window=-1.0)


def test_cost_of_transport():
    assert metrics.cost_of_transport(100.0, 10.0, 4.0) == pytest.approx(2.5)
    assert metrics.cost_of_transport(100.0, 10.0, -4.0) == pytest.approx(2.5)
    assert metrics.cost_of_transport(100.0, 10.0, 0.0) == float("inf")
    with pytest.raises(ValueError, match="weight"):
        metrics.cost_of_transport(1.0, 0.0, 1.0)


def test_episode_metrics_of_a_known_episode():
    time = np.linspace(0.0, 2.0, 41)
    lags = np.full((40, 8), 90.0)
    result = metrics.episode_metrics(time, 1.0 + 0.4 * time, np.full(40, 0.5), lags, weight=10.0, ended_early=True)
    assert result["forward_speed"] == pytest.approx(0.4)
    assert result["distance"] == pytest.approx(0.8)
    assert result["actuation_work"] == pytest.approx(20.0)
    assert result["cost_of_transport"] == pytest.approx(20.0 / (10.0 * 0.8))
    assert result["mean_lag_deg"] == pytest.approx(90.0)
    assert result["metachronal_order"] == pytest.approx(1.0)
    assert result["ended_early"] == 1.0 and result["episode_seconds"] == pytest.approx(2.0)
    with pytest.raises(ValueError, match="T\\+1"):
        metrics.episode_metrics(time[:-1], time[:-1], np.full(40, 0.5), lags, weight=10.0, ended_early=False)


def test_leg_turns_count_net_rotation_not_jiggle():
    time, wave = synthetic_angles("wave")  # every leg at -0.5 rad/s for 20 s: -10 rad
    assert metrics.leg_turns(wave) == pytest.approx(np.full(9, -10.0 / (2.0 * np.pi)))
    assert np.all(np.abs(metrics.leg_turns(synthetic_angles("jitter")[1])) < 0.01)
    wrapped = np.angle(np.exp(1j * wave))  # the env reports angles in (-pi, pi]
    assert metrics.leg_turns(wrapped) == pytest.approx(metrics.leg_turns(wave))
    with pytest.raises(ValueError, match="T\\+1"):
        metrics.leg_turns(wave[:1])
