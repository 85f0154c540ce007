"""agents/study.py: learning curves, update statistics, collected runs, placements and the Pareto front."""

import json
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

from agents import study
from agents.evaluate import METRICS, summarize


def test_thesis_rows_run_where_the_thesis_controller_is_defined():
    assert study.thesis_envs("CiliaBotRate-v1", {"actuated_legs": 3}) == (("CiliaBotRate-v1", {"actuated_legs": 3}),)
    assert study.thesis_envs("CiliaBotReduced-v1", {}) == (("CiliaBotReduced-v1", {}),
                                                          ("CiliaBotRate-v1", {"actuated_legs": 3}))
    assert study.thesis_envs("CiliaBotShear-v0", {}) == (("CiliaBotRate-v0", {}),)
    torsion = {"config_overrides": {"springs.torsion": 50.0}}
    assert study.thesis_envs("CiliaBotReduced-v2", torsion) == (
        ("CiliaBotReduced-v2", torsion), ("CiliaBotRate-v2", {"actuated_legs": 3, **torsion}))


def test_study_learning_curves_are_drawn_from_the_evaluations(tmp_path):
    directories = []
    for seed in range(2):
        directory = tmp_path / f"ppo_full_rate_seed{seed}"
        directory.mkdir()
        np.savez(directory / "evaluations.npz", timesteps=np.array([1000, 2000, 3000]),
                 results=np.array([[1.0, 1.2], [2.0, 2.1], [3.0 + seed, 3.1]]))
        (directory / "train_summary.json").write_text(json.dumps({"num_timesteps": 3000, "wall_clock_seconds": 360.0}))
        directories.append(directory)
    curves = study.load_curves(directories)
    out = study.learning_curves("ppo_full_rate", curves, tmp_path / "curves.png", references=[("thesis controller", 159.0)])
    assert out is not None and out.stat().st_size > 10_000
    assert study.load_curves([tmp_path / "missing"]) == []
    assert study.learning_curves("ppo_full_rate", [], tmp_path / "none.png") is None
    # seed means 1.1, 2.05, 3.05 and 1.1, 2.05, 3.55: over seeds 1.1, 2.05, 3.3
    assert study.mean_curve_text(curves).endswith("1000: 1.1, 2000: 2.0, 3000: 3.3.")
    np.testing.assert_allclose(curves[0].hours, [1 / 30, 2 / 30, 0.1])  # no progress logs: linear in the total


def test_curve_of_an_unfinished_resumed_run_joins_its_evaluation_files(tmp_path):
    (tmp_path / "eval").mkdir()
    # the first segment evaluated at 100 and 200 and was resumed from its 100-step checkpoint
    np.savez(tmp_path / "eval" / "evaluations_until_100.npz", timesteps=np.array([100, 200]),
             results=np.array([[1.0], [9.0]]))
    np.savez(tmp_path / "eval" / "evaluations.npz", timesteps=np.array([200, 300]), results=np.array([[2.0], [3.0]]))
    (tmp_path / "train_summary.json").write_text(json.dumps({"num_timesteps": 300, "wall_clock_seconds": 3600.0}))
    (curve,) = study.load_curves([tmp_path])
    assert curve.timesteps.tolist() == [100, 200, 300] and curve.returns.tolist() == [1.0, 2.0, 3.0]


def test_wall_clock_of_a_resumed_run_is_that_of_a_run_that_went_straight_through(tmp_path):
    header = "time/iterations,time/total_timesteps,time/time_elapsed,train/loss\n"
    (tmp_path / "progress.csv").write_text(header + "1,2048,10,\n2,4096,20,0.5\n3,6144,30,0.4\n4,8192,40,0.3\n")
    # resumed from the 4096-step checkpoint: its clock restarts, the first run's later rows are lost work
    (tmp_path / "progress_resumed_at_4096.csv").write_text(header + "3,6144,5,0.4\n4,8192,10,0.3\n")
    hours = study.wall_clock_hours(tmp_path, np.array([2048, 4096, 6144, 8192]))
    np.testing.assert_allclose(3600 * hours, [10, 20, 25, 30])


def _progress_log(run_dir: Path, segment: str, text: str) -> None:
    """An agents.train progress log: ``segment`` is ``logs`` or ``logs_resumed_at_<N>``."""
    (run_dir / segment).mkdir()
    (run_dir / segment / "progress.csv").write_text(text)


def test_update_statistics_follow_the_run_that_went_straight_through(tmp_path):
    header = "time/total_timesteps,train/approx_kl,train/clip_fraction,train/std\n"
    # the first row has no update yet; the rows past 4096 were lost work of a stopped process
    _progress_log(tmp_path, "logs", header + "2048,,,\n4096,0.01,0.1,0.5\n6144,0.9,0.9,0.9\n")
    _progress_log(tmp_path, "logs_resumed_at_4096", header + "6144,0.02,0.2,0.4\n8192,0.04,0.3,0.3\n")
    run = study.update_statistics(tmp_path)
    assert run.timesteps.tolist() == [4096, 6144, 8192]
    assert run.approx_kl.tolist() == [0.01, 0.02, 0.04] and run.std.tolist() == [0.5, 0.4, 0.3]
    assert study.windowed_medians(run.timesteps, run.clip_fraction, 4096) == [(4096, 0.1), (8192, 0.25)]
    with pytest.raises(ValueError, match="no PPO update statistics"):
        study.update_statistics(tmp_path / "missing")


def test_study_collect_copies_what_evaluation_needs(tmp_path):
    from agents.study import RUN_FILES, collect_run

    run = tmp_path / "runs" / "ppo_full_rate_seed7"
    (run / "eval").mkdir(parents=True)
    for name in RUN_FILES:
        (run / name).write_text(name)
    for segment in ("logs", "logs_resumed_at_128"):
        (run / segment).mkdir()
        (run / segment / "progress.csv").write_text(segment)
    target = collect_run(run, models=tmp_path / "models")
    assert sorted(p.name for p in target.iterdir()) == sorted([Path(n).name for n in RUN_FILES]
                                                              + ["progress.csv", "progress_resumed_at_128.csv"])
    assert (target / "progress_resumed_at_128.csv").read_text() == "logs_resumed_at_128"
    assert (target / "evaluations.npz").read_text() == "eval/evaluations.npz"
    (run / "vecnormalize.pkl").unlink()
    with pytest.raises(FileNotFoundError, match="vecnormalize.pkl"):
        collect_run(run, models=tmp_path / "other")


def test_study_averages_phase_lags_over_seeds_on_the_circle():
    from agents.study import mean_over_seeds, spread_over_seeds

    assert abs(abs(mean_over_seeds("mean_lag_deg", [170.0, -170.0])) - 180.0) < 1e-9  # not 0
    assert spread_over_seeds("mean_lag_deg", [90.0, 90.0]) < 1e-6
    assert mean_over_seeds("forward_speed", [0.1, 0.3]) == pytest.approx(0.2)
    assert spread_over_seeds("forward_speed", [0.1, 0.3]) == pytest.approx(0.1)


def test_study_mean_curve_uses_the_sparsest_seeds_timesteps_in_their_common_range():
    from agents.study import Curve, common_evaluations

    coarse = Curve("seed0", np.array([10, 20, 30]), np.array([1.0, 2.0, 3.0]), np.zeros(3))
    fine = Curve("seed1", np.array([5, 10, 15, 20, 25, 30]), np.array([0.0, 10.0, 0.0, 20.0, 0.0, 30.0]), np.zeros(6))
    steps, returns = common_evaluations([coarse, fine])
    assert steps.tolist() == [10, 20, 30]
    assert returns.tolist() == [[1.0, 2.0, 3.0], [10.0, 20.0, 30.0]]
    # a run resumed at 23 evaluates at 33, 43, ...: the other seed is interpolated onto its steps
    every_ten = Curve("seed0", np.array([10, 20, 30, 40]), np.array([1.0, 2.0, 3.0, 4.0]), np.zeros(4))
    resumed = Curve("seed2", np.array([10, 20, 33, 43]), np.array([1.0, 2.0, 3.3, 4.3]), np.zeros(4))
    steps, returns = common_evaluations([every_ten, resumed])
    assert steps.tolist() == [10, 20, 33]
    np.testing.assert_allclose(returns, [[1.0, 2.0, 3.3], [1.0, 2.0, 3.3]])


def test_every_leg_placement_actuates_k_distinct_legs():
    for k, places in study.PLACEMENTS.items():
        for place, legs in places.items():
            assert len(set(legs)) == k and all(0 <= leg < 9 for leg in legs), (k, place)
            env = gym.make(study.PLACEMENT_ENV, actuated_legs=legs)
            assert env.action_space.shape == (k,) and env.unwrapped.actuated.tolist() == sorted(legs), (k, place)


def test_curve_study_names_a_directory_that_is_no_run(tmp_path):
    with pytest.raises(ValueError, match="not <study>_seed<S>"):
        study.curve_study([tmp_path / "nonsense"], 1, 0)
    with pytest.raises(ValueError, match="no evaluations in .*v1_ppo_full_rate_seed3"):
        study.curve_study([tmp_path / "v1_ppo_full_rate_seed3"], 1, 0)
    with pytest.raises(ValueError, match="runs of one study"):
        study.curve_study([tmp_path / "v1_ppo_full_rate_seed3", tmp_path / "v2_ppo_full_rate_seed0"], 1, 0)


def test_curves_draw_the_thesis_controller_where_the_env_has_one_and_the_bar_in_moment_mode(tmp_path, monkeypatch):
    drawn, evaluated = {}, []

    def fake_metrics(env_id, env_kwargs, policy, episodes, seed, policy_kwargs=None):
        evaluated.append((env_id, policy, policy_kwargs))
        return [], {"episode_return": {"mean": {"thesis": 10.0, "constant": 300.0}[policy]}}

    monkeypatch.setattr(study, "evaluate_policy_metrics", fake_metrics)
    monkeypatch.setattr(study, "RESULTS", tmp_path / "results")

    def fake_curves(name, curves, out, references=()):
        drawn[name] = list(references)
        return out

    monkeypatch.setattr(study, "learning_curves", fake_curves)
    for name in ("v2_ppo_full_moment_sde_kl", "v2_ppo_shear_sde_kl", "v2_ppo_full_rate_sde_kl"):
        run_dir = tmp_path / f"{name}_seed0"
        (run_dir / "eval").mkdir(parents=True)
        np.savez(run_dir / "eval" / "evaluations.npz", timesteps=np.array([100]), results=np.array([[1.0]]))
        (run_dir / "train_summary.json").write_text(json.dumps({"num_timesteps": 100, "wall_clock_seconds": 6.0}))
        study.curve_study([run_dir], 1, 0)
    assert drawn["v2_ppo_full_moment_sde_kl"] == [("sampled thesis P-law", 10.0),
                                                  ("open-loop bar (constant -max_moment)", 300.0)]
    assert ("CiliaBot-v2", "constant", {"action": -1.0}) in evaluated
    assert drawn["v2_ppo_shear_sde_kl"] == []  # the shear env has no thesis controller
    assert drawn["v2_ppo_full_rate_sde_kl"] == [("thesis controller", 10.0)]


def test_the_thesis_front_is_linear_between_its_points_and_flat_beyond_them():
    front = [study.ParetoPoint("fast", 0.75, 1.06), study.ParetoPoint("slow", 0.1, 0.4),
             study.ParetoPoint("thesis", 0.4, 0.65)]
    # points that another one dominates (slower at more cost) change nothing
    sweep = front + [study.ParetoPoint("dip", 0.35, 0.7), study.ParetoPoint("costlier twin", 0.4, 0.66)]
    for points in (front, sweep):
        assert study.front_speed(points, 0.65) == pytest.approx(0.4)
        assert study.front_speed(points, 0.855) == pytest.approx(0.575)
        assert study.front_speed(points, 2.0) == pytest.approx(0.75)  # more cost buys no more speed
        assert study.front_speed(points, 0.3) is None  # cheaper than every point of the front
        assert study.front_cost(points, 0.575) == pytest.approx(0.855)
        assert study.front_cost(points, 0.05) == pytest.approx(0.4)  # slower than every point: the cheapest cost
        assert study.front_cost(points, 0.8) is None  # faster than every point of the front


def test_the_pareto_front_keeps_the_points_no_other_one_dominates_by_rising_cost():
    point = study.ParetoPoint
    sweep = [point("a", 0.40, 0.65), point("b", 0.35, 0.59), point("c", 0.36, 0.63), point("d", 0.42, 0.64),
             point("e", 0.42, 0.70), point("f", 0.30, 0.60), point("g", 0.42, 0.64)]
    # c is slower than d at a lower cost, so on the front; a is slower than d at more cost; e and g
    # are as fast as d at more and at the same cost
    assert [p.name for p in study.pareto_front(sweep)] == ["b", "c", "d"]


def test_pareto_study_marks_the_sweeps_front_and_judges_each_model_against_it(tmp_path, monkeypatch):
    model = tmp_path / "v2_ppo_energy_rate_residual_gaussian_seed0" / "model.zip"
    model.parent.mkdir()
    model.write_bytes(b"")
    (model.parent / "env.json").write_text(json.dumps({"env_id": "CiliaBotRate-v2",
                                                       "env_kwargs": {"ctrl_cost_weight": 0.01}}))

    def fake_metrics(env_id, env_kwargs, policy, episodes, seed, policy_kwargs=None):
        # speed 0.8 omega; the cost of transport rises with omega but for a dip at 0.7 rad/s
        omega = policy_kwargs["omega"] if policy == "thesis" else None
        speed, cost = (0.5, 0.75) if omega is None else (0.8 * omega, 0.4 + 0.6 * omega - 0.2 * (omega == 0.7))
        row = {name: 0.5 for name in METRICS} | {"forward_speed": speed, "cost_of_transport": cost,
                                                 "ended_early": False, "mean_action": [0.0], "leg_turns": [0.0]}
        return [row], summarize([row])

    monkeypatch.setattr(study, "evaluate_policy_metrics", fake_metrics)
    monkeypatch.setattr(study, "RESULTS", tmp_path / "results")
    text = study.pareto_study([model], episodes=1, seed=100)
    marked = [line.split(" | ")[0].rsplit(" ", 1)[-1] for line in text.splitlines() if line.endswith("| front |")]
    # the dip at 0.7 (speed 0.56, CoT 0.62) dominates the omegas above its CoT (0.367) and below 0.7
    assert "0.7" in marked and "0.69" not in marked and "0.37" not in marked and "0.36" in marked
    assert len(marked) == len(study.PARETO_OMEGAS) - sum(0.367 < omega < 0.7 for omega in study.PARETO_OMEGAS)
    # the model's 0.5 m/s at CoT 0.75: the front runs from the dip to 0.71 rad/s (0.568 m/s at CoT
    # 0.826) there, and from 0.36 rad/s (0.288 m/s at 0.616) to the dip at its speed: it does not dominate,
    # 11.5 % slower than the front at its cost and 17.5 % costlier at its speed
    assert text.rstrip().endswith(f"| {model} | 0.5000 | 0.7500 | 0.5650 | 0.6191 | -11.5 | -17.5 | no |")
    assert (tmp_path / "results" / "pareto_rate.png").stat().st_size > 0


def test_pareto_study_refuses_a_model_of_other_dynamics(tmp_path):
    model = tmp_path / "model.zip"
    model.write_bytes(b"")
    (tmp_path / "env.json").write_text(json.dumps({"env_id": "CiliaBotShear-v2", "env_kwargs": {}}))
    with pytest.raises(ValueError, match="not on CiliaBotRate-v2's dynamics"):
        study.pareto_study([model], episodes=1, seed=0)


@pytest.mark.parametrize("option", ["--pareto", "--placements"])
def test_a_missing_model_is_a_usage_error_naming_the_option(option, tmp_path, capsys):
    with pytest.raises(SystemExit) as exit_info:
        study.main([option, str(tmp_path / "no_model.zip"), "--episodes", "1"])
    assert exit_info.value.code == 2
    assert f"{option}: policy: " in capsys.readouterr().err


def test_the_interval_over_seeds_is_students_t_on_the_sample_std():
    low, high = study.mean_interval([1.0, 2.0, 3.0])
    half_width = 4.302652729911275 / np.sqrt(3)  # t(0.975, 2 dof) x sample std 1 / sqrt(3)
    assert (low, high) == pytest.approx((2.0 - half_width, 2.0 + half_width))
    assert study.mean_interval([1.0, 3.0], level=0.5) == pytest.approx((1.0, 3.0))  # t(0.75, 1) = 1
    with pytest.raises(ValueError, match="at least 2 seeds"):
        study.mean_interval([1.0])


def test_seeds_study_tabulates_each_seed_and_the_interval_of_their_mean(tmp_path, monkeypatch):
    models = []
    for seed, speed in enumerate((0.010, 0.020, 0.015)):
        run_dir = tmp_path / f"v2_ppo_shear_sde_kl_seed{seed}"
        (run_dir / "checkpoints").mkdir(parents=True)
        (run_dir / "env.json").write_text(json.dumps({"env_id": "CiliaBotShear-v2", "env_kwargs": {}}))
        models.append(run_dir / ("model.zip" if seed else "checkpoints/ppo_100_steps.zip"))
        models[-1].write_text(str(speed))

    def fake_metrics(env_id, env_kwargs, policy, episodes, seed, policy_kwargs=None):
        # one episode row in agents.evaluate's format, summarised by its own summarize
        speed = float(Path(policy).read_text()) if policy.endswith(".zip") else 0.0
        row = {name: 0.5 for name in METRICS} | {"forward_speed": speed, "ended_early": False,
                                                 "mean_action": [0.0], "leg_turns": [0.0]}
        return [row], summarize([row])

    monkeypatch.setattr(study, "evaluate_policy_metrics", fake_metrics)
    monkeypatch.setattr(study, "RESULTS", tmp_path / "results")
    text = study.seeds_study(models, episodes=1, seed=100)
    assert "| **PPO, mean ± std over 3 seeds** | 0.0150 ± 0.0041 | 0.50 ± 0.00 |" in text
    assert all(line.count("|") == len(study.SEED_COLUMNS) + 3 for line in text.splitlines() if line.startswith("| "))
    low, high = study.mean_interval([0.010, 0.020, 0.015])
    assert f"[{low:.4f}, {high:.4f}] m/s; it excludes 0." in text
    # shear has no thesis controller: it is the P-law on the rate env of the same version
    assert [line.split(" | ")[0] for line in text.splitlines()[-5:-2]] == [
        "| thesis (on CiliaBotRate-v2)", "| zero", "| random"]
    assert (tmp_path / "results" / "v2_ppo_shear_sde_kl_seeds.md").read_text() == text
    # the runs' best models keep a table of their own
    best_models = []
    for model in models:
        (study.run_dir_of(model) / "best").mkdir()
        best_models.append(study.run_dir_of(model) / "best" / "best_model.zip")
        best_models[-1].write_text("0.03")
    best_text = study.seeds_study(best_models, episodes=1, seed=100)
    assert "| **PPO, mean ± std over 3 seeds** | 0.0300 ± 0.0000 |" in best_text
    assert best_text.startswith("# v2_ppo_shear_sde_kl: the best model of each seed's training-time evaluations")
    assert (tmp_path / "results" / "v2_ppo_shear_sde_kl_best_seeds.md").read_text() == best_text
    assert (tmp_path / "results" / "v2_ppo_shear_sde_kl_seeds.md").read_text() == text


def test_moment_studies_add_the_open_loop_bar_to_the_named_policies(monkeypatch):
    calls = []

    def fake_metrics(env_id, env_kwargs, policy, episodes, seed, policy_kwargs=None):
        calls.append((env_id, env_kwargs, policy, policy_kwargs))
        return [], {}

    monkeypatch.setattr(study, "evaluate_policy_metrics", fake_metrics)
    moment = study.STUDIES["v2_ppo_reduced5_moment_sde_kl"]
    labels = [label for label, _ in study.named_policy_summaries(moment, moment.env_id, moment.env_kwargs, 1, 0)]
    assert labels[-1].endswith("(the open-loop bar)") and len(labels) == 5  # thesis twice, zero, random, bar
    assert calls[-1] == ("CiliaBot-v2", {"actuated_legs": 5}, "constant", {"action": -1.0})
    calls.clear()
    rate = study.STUDIES["v2_ppo_reduced5_rate_sde_kl"]
    list(study.named_policy_summaries(rate, rate.env_id, rate.env_kwargs, 1, 0))
    assert [call[2] for call in calls] == ["thesis", "zero", "random"]


def test_seeds_study_refuses_one_seed_or_models_of_two_studies(tmp_path):
    one = tmp_path / "v2_ppo_shear_sde_kl_seed0" / "model.zip"
    other = tmp_path / "v2_ppo_full_rate_sde_kl_seed0" / "model.zip"
    with pytest.raises(ValueError, match="at least 2 seeds"):
        study.seeds_study([one], episodes=1, seed=0)
    with pytest.raises(ValueError, match="one study"):
        study.seeds_study([one, other], episodes=1, seed=0)


def test_value_range_cells():
    assert study._value_range(np.array([-1.5, -1.48])) == "-1.50 to -1.48"
    assert study._value_range(np.array([0.281, 0.283])) == "0.28"
    assert study._value_range(np.array([])) == "-"


def test_the_torsion_study_drives_k_legs_of_an_env_with_torsion_springs():
    for k, legs in study.TORSION_PLACEMENTS.items():
        assert len(set(legs)) == k
    assert study.TORSION_STIFFNESSES[0] == 0.0  # the thesis robot's row comes first
    env = gym.make(study.PLACEMENT_ENV, actuated_legs=study.TORSION_PLACEMENTS[3],
                   config_overrides={"springs.torsion": study.TORSION_STIFFNESSES[-1]})
    model = env.unwrapped.scene.model
    assert model.has_torsion and model.torsion_stiffness == study.TORSION_STIFFNESSES[-1]
    assert env.action_space.shape == (3,)


def test_held_noise_is_held_for_its_steps_then_redrawn_and_clipped():
    class Constant:
        def predict(self, observation):
            return np.array([-0.5, 0.9]), None

    policy = study.HeldNoisePolicy(Constant(), std=0.3, hold=3, rng=np.random.default_rng(0))
    actions = np.array([policy.predict(None)[0] for _ in range(6)])
    assert np.all(actions[:3] == actions[0]) and np.all(actions[3:] == actions[3])
    assert not np.allclose(actions[0], actions[3]) and np.all(np.abs(actions) <= 1.0)
    quiet = study.HeldNoisePolicy(Constant(), std=0.0, hold=3, rng=np.random.default_rng(0))
    np.testing.assert_allclose(quiet.predict(None)[0], [-0.5, 0.9])


def test_exploring_returns_pair_each_evaluation_with_the_nearest_progress_row(tmp_path):
    header = "time/total_timesteps,rollout/ep_rew_mean\n"
    _progress_log(tmp_path, "logs", header + "2048,\n4096,-70\n6144,-60\n8192,-99\n")
    # resumed at 6144: the first process's row at 8192 was lost work
    _progress_log(tmp_path, "logs_resumed_at_6144", header + "8192,-50\n")
    (tmp_path / "eval").mkdir()
    np.savez(tmp_path / "eval" / "evaluations.npz", timesteps=np.array([4000, 8000]), results=np.array([[5.0], [-3.0]]))
    assert study.exploring_returns(tmp_path) == [(4000, -70.0, 5.0), (8000, -50.0, -3.0)]
    with pytest.raises(ValueError, match="rollout/ep_rew_mean"):
        study.exploring_returns(tmp_path / "missing")


def _model_trained_on(directory: Path, env_id: str, env_kwargs: dict) -> Path:
    directory.mkdir()
    (directory / "model.zip").write_bytes(b"")
    (directory / "env.json").write_text(json.dumps({"env_id": env_id, "env_kwargs": env_kwargs}))
    return directory / "model.zip"


def test_placement_models_are_grouped_by_their_driven_legs(tmp_path):
    ends = _model_trained_on(tmp_path / "ends", "CiliaBotRate-v2", {"actuated_legs": [8, 0]})
    odd = _model_trained_on(tmp_path / "odd", "CiliaBotRate-v2", {"actuated_legs": 5})
    assert study.placement_models([ends, odd]) == {(0, 8): [ends], (0, 2, 4, 6, 8): [odd]}
    torsion = _model_trained_on(tmp_path / "torsion", "CiliaBotRate-v2",
                                {"actuated_legs": 3, "config_overrides": {"springs.torsion": 50.0}})
    with pytest.raises(ValueError, match="actuated_legs only"):
        study.placement_models([torsion])
    unplaced = _model_trained_on(tmp_path / "unplaced", "CiliaBotRate-v2", {"actuated_legs": [1, 3]})
    with pytest.raises(ValueError, match="none of the placements"):
        study.placement_study(episodes=1, seed=0, models=[unplaced])


def test_gsde_exploration_scales_with_exp_log_std_init():
    # same seed, same network and states: only the noise weights' scale differs, by exp(-2 - -4);
    # SB3's gSDE adds 1e-6 to each action's variance
    loud = study.initial_action_std("v2_ppo_energy_rate_residual", steps=20)
    quiet = study.initial_action_std("v2_ppo_energy_rate_residual_lowstd", steps=20)
    assert 0.0 < quiet < loud < 1.0
    np.testing.assert_allclose((loud**2 - 1e-6) / (quiet**2 - 1e-6), np.exp(4.0), rtol=1e-4)


def test_placement_figure_draws_the_thesis_controller_beside_the_models(tmp_path, monkeypatch):
    monkeypatch.setattr(study, "RESULTS", tmp_path)

    def summary(speed, cost):
        return {"forward_speed": {"mean": speed}, "cost_of_transport": {"mean": cost}}

    bars = [study.PlacementBar("1\n(rear)", summary(0.09, 0.44), [summary(0.13, 0.9)]),
            study.PlacementBar("1, 9\n(spread)", summary(0.1, 0.54), [summary(0.22, 1.1), summary(0.2, 1.0)])]
    out = study.placement_figure(bars, episodes=3, seed=100)
    assert out == tmp_path / "placements.png" and out.stat().st_size > 10_000
