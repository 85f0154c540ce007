"""agents/evaluate.py: policy evaluation, its CLI, and that it never guesses the env."""

import json
import shutil

import gymnasium as gym
import numpy as np
import pytest
from PIL import Image

from agents import evaluate
from cilia_gym.policies import ThesisPolicy


def test_thesis_policy_evaluation_matches_a_direct_rollout():
    env_kwargs = {"episode_seconds": 5.0}
    rows, summary = evaluate.evaluate_policy_metrics("CiliaBotRate-v0", env_kwargs, "thesis", episodes=1, seed=7)
    env = gym.make("CiliaBotRate-v0", **env_kwargs)
    policy = ThesisPolicy(env)
    observation, _ = env.reset(seed=7)
    done = False
    while not done:
        observation, _, terminated, truncated, info = env.step(policy.predict(observation)[0])
        done = terminated or truncated
    assert rows[0]["distance"] == pytest.approx(info["distance_travelled"], rel=1e-9)
    assert rows[0]["actuation_work"] == pytest.approx(info["total_actuation_work"], rel=1e-9)
    assert rows[0]["distance"] > 1.0 and rows[0]["ended_early"] == 0.0
    assert abs(summary["mean_lag_deg"]["mean"] - 90.0) < 3.0
    assert summary["metachronal_order"]["mean"] > 0.95
    # the thesis gait is a travelling wave of every leg at about 90 degrees
    assert summary["wave_order"]["mean"] > 0.95 and summary["turning_fraction"]["mean"] > 0.95
    assert abs(rows[0]["wave_lag_deg"] - 90.0) < 3.0


def test_evaluate_cli_writes_csv_json_and_gif(tmp_path):
    evaluate.main(["--policy", "zero", "--env", "CiliaBotRate-v0", "--env-kwargs", '{"episode_seconds": 0.5}',
                   "--episodes", "2", "--seed", "3", "--out", str(tmp_path), "--video"])
    episodes = (tmp_path / "episodes.csv").read_text().splitlines()
    assert len(episodes) == 3 and episodes[1].startswith("3,") and episodes[2].startswith("4,")
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["episodes"] == 2 and summary["fraction_ended_early"] == 0.0
    assert summary["episode_seconds"]["mean"] == pytest.approx(0.5)
    with Image.open(tmp_path / "episode0.gif") as gif:
        assert gif.n_frames == 11  # reset + 10 steps


def test_named_policy_kwargs_reach_the_policy_and_bad_ones_are_named():
    kwargs = {"episode_seconds": 0.5}
    _, slow = evaluate.evaluate_policy_metrics("CiliaBotRate-v0", kwargs, "thesis", 1, 0, policy_kwargs={"omega": 0.25})
    _, fast = evaluate.evaluate_policy_metrics("CiliaBotRate-v0", kwargs, "thesis", 1, 0, policy_kwargs={"omega": 1.0})
    assert slow["policy_kwargs"] == {"omega": 0.25}
    assert fast["distance"]["mean"] > 2.0 * slow["distance"]["mean"] > 0.0
    # in rate mode the thesis controller is the constant action -omega / max_rate on every leg
    np.testing.assert_allclose(slow["mean_action"], [-0.25] * 9)
    np.testing.assert_allclose(fast["mean_action"], [-1.0] * 9)
    # ... so every leg turns by about -omega t / 2 pi (the P-law tracks the rate to within 7 % here)
    np.testing.assert_allclose(slow["leg_turns"], [-0.25 * 0.5 / (2 * np.pi)] * 9, rtol=0.07)
    np.testing.assert_allclose(fast["leg_turns"], [-1.0 * 0.5 / (2 * np.pi)] * 9, rtol=0.07)
    with pytest.raises(ValueError, match="policy_kwargs.*'zero'"):
        evaluate.evaluate_policy_metrics("CiliaBotRate-v0", kwargs, "zero", 1, 0, policy_kwargs={"omega": 1.0})
    # the constant policy (the open-loop bar at -1) drives the actuated legs only
    _, constant = evaluate.evaluate_policy_metrics("CiliaBot-v2", {**kwargs, "actuated_legs": 3}, "constant", 1, 0,
                                                   policy_kwargs={"action": -0.5})
    np.testing.assert_allclose(constant["mean_action"], [-0.5] * 3)


@pytest.mark.parametrize("argv, message", [
    (["--policy", "nonsense"], "neither one of thesis, zero, random"),
    (["--policy", "missing/model.zip"], "nor an existing model file"),
    (["--policy", "zero", "--env-kwargs", "{bad json"], "--env-kwargs: invalid JSON"),
    (["--policy", "thesis", "--policy-kwargs", "[1]"], "--policy-kwargs: expected a JSON object"),
    (["--policy", "thesis"], "--env: env: the named policy 'thesis' fits several envs"),
])
def test_evaluate_cli_rejects_bad_input(argv, message, capsys):
    with pytest.raises(SystemExit):
        evaluate.main([*argv, "--episodes", "1", "--seed", "0"])
    assert message in capsys.readouterr().err


@pytest.mark.slow
def test_evaluate_never_guesses_the_env_and_never_reuses_an_output_directory(trained_run, tmp_path, capsys):
    _, result = trained_run
    model = tmp_path / "no_spec" / "model.zip"
    model.parent.mkdir()
    shutil.copy(result.out_dir / "model.zip", model)
    with pytest.raises(ValueError, match="has no env.json"):
        evaluate.evaluate_policy_metrics(None, None, str(model), episodes=1, seed=0)
    (tmp_path / "used").mkdir()
    (tmp_path / "used" / "summary.json").write_text("{}")
    with pytest.raises(SystemExit):
        evaluate.main(["--policy", "zero", "--env", "CiliaBotRate-v1", "--episodes", "1", "--seed", "0",
                       "--out", str(tmp_path / "used")])
    assert "already holds results" in capsys.readouterr().err
