# PPO hyperparameters of every study, in the style of rl-zoo3's hyperparams/ppo.yml: shared
# defaults as YAML anchors (`<<: *name` merges them; a key written after it overrides),
# one entry per study. Keys starting with "_" are templates, not studies.
#
#   python -m agents.train --config configs/agents/ppo.yml --study v1_ppo_full_rate --seed 0
#
# Each entry names its env (`env:`); `description` says what the study asks; every other key
# is rl-zoo3's (n_envs, n_timesteps, normalize, env_kwargs, policy_kwargs, ... -> PPO(...)).
# Every run writes the resolved entry (config.yml), its arguments (args.yml) and
# train_summary.json (git commit, package versions) into its output directory.

_ppo: &ppo
  policy: 'MlpPolicy'
  normalize: true
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  # log_std_init=-1 (action std 0.37): with std 1 the actions mostly saturate at +-1
  policy_kwargs: "dict(log_std_init=-1, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  monitor_kwargs: "dict(info_keywords=('distance_travelled', 'total_actuation_work'))"

# --- the -v1 wave: 16 robots in the native batched env (one process, both cores), 1e6 steps
_v1: &v1
  <<: *ppo
  n_timesteps: !!float 1e6
  n_envs: 16
  n_steps: 128
  batch_size: 256

v1_ppo_full_rate:
  <<: *v1
  env: CiliaBotRate-v1
  description: all 9 legs, the action is each leg's target basal rate (omega_i = action_i * 1 rad/s), tracked by the thesis P-law

v1_ppo_full_moment:
  <<: *v1
  env: CiliaBot-v1
  description: all 9 legs actuated by base moments (+-40 N m, the -v1 default)

v1_ppo_reduced3_rate:
  <<: *v1
  env: CiliaBotRate-v1
  description: only legs 1, 5, 9 actuated (target rates), the other six passive on the basal springs
  env_kwargs: {actuated_legs: 3}

v1_ppo_reduced5_rate:
  <<: *v1
  env: CiliaBotRate-v1
  description: legs 1, 3, 5, 7, 9 actuated (target rates), the other four passive on the basal springs
  env_kwargs: {actuated_legs: 5}

v1_ppo_reduced3_moment:
  <<: *v1
  env: CiliaBotReduced-v1
  description: legs 1, 5, 9 actuated by base moments (+-40 N m), the other six passive

v1_ppo_energy_rate:
  <<: *v1
  env: CiliaBotRate-v1
  description: all 9 legs (target rates), reward = speed - 0.01 x actuation power
  env_kwargs: {ctrl_cost_weight: 0.01}

v1_ppo_shear:
  <<: *v1
  env: CiliaBotShear-v1
  description: internal shear densities only (3 control points per leg), no base moments

# --- -v2 (v1 with the tip friction ramped in over 1 mm, no chatter of grazing tips): same budgets
v2_ppo_full_rate:
  <<: *v1
  env: CiliaBotRate-v2
  description: all 9 legs, the action is each leg's target basal rate (omega_i = action_i * 1 rad/s), tracked by the thesis P-law

# gSDE (Raffin et al. 2022, rl-zoo3's pybullet settings): a leg's angle integrates its
# rate, so independent noise at every 0.05 s step averages out; noise held for 2 s turns legs
_v2_sde: &v2_sde
  <<: *v1
  use_sde: true
  sde_sample_freq: 40
  # gSDE's log_std scales the noise weights: -2 gives an action std of ~0.66 on 64 tanh features
  # (the thesis gait's states, agents/results/energy_landscape.md)
  policy_kwargs: "dict(log_std_init=-2, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

v2_ppo_full_rate_sde:
  <<: *v2_sde
  env: CiliaBotRate-v2
  description: as v2_ppo_full_rate, with gSDE exploration whose noise is resampled every 40 control steps (2 s)

# both gSDE seeds' updates grew as their std shrank, to approximate KL 0.4-0.5 and clip
# fraction 0.8 at 1e6 (agents/results/v2_ppo_full_rate_sde_vs_v2_ppo_full_rate_sde_kl_vs_v2_ppo_full_rate_updates.md);
# SB3's target_kl ends an update's epochs once the KL passes 1.5 x target_kl
_v2_sde_kl: &v2_sde_kl
  <<: *v2_sde
  target_kl: 0.05

v2_ppo_full_rate_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBotRate-v2
  description: as v2_ppo_full_rate_sde, with each update's epochs stopped once its approximate KL passes 0.075

v2_ppo_full_moment:
  <<: *v1
  env: CiliaBot-v2
  description: all 9 legs actuated by base moments (+-40 N m, the -v2 default)

v2_ppo_reduced3_rate:
  <<: *v1
  env: CiliaBotRate-v2
  description: only legs 1, 5, 9 actuated (target rates), the other six passive on the basal springs
  env_kwargs: {actuated_legs: 3}

v2_ppo_reduced5_rate:
  <<: *v1
  env: CiliaBotRate-v2
  description: legs 1, 3, 5, 7, 9 actuated (target rates), the other four passive on the basal springs
  env_kwargs: {actuated_legs: 5}

v2_ppo_reduced3_moment:
  <<: *v1
  env: CiliaBotReduced-v2
  description: legs 1, 5, 9 actuated by base moments (+-40 N m), the other six passive

v2_ppo_energy_rate:
  <<: *v1
  env: CiliaBotRate-v2
  description: all 9 legs (target rates), reward = speed - 0.01 x actuation power
  env_kwargs: {ctrl_cost_weight: 0.01}

v2_ppo_shear:
  <<: *v1
  env: CiliaBotShear-v2
  description: internal shear densities only (3 control points per leg), no base moments

# the same studies with gSDE held for 2 s, which made v2_ppo_full_rate faster and drive more legs
v2_ppo_full_moment_sde:
  <<: *v2_sde
  env: CiliaBot-v2
  description: as v2_ppo_full_moment (base moments, +-40 N m), with gSDE held for 2 s

# with bounded updates, which held all three seeds of v2_ppo_full_rate_sde_kl on their plateaus
v2_ppo_full_moment_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBot-v2
  description: as v2_ppo_full_moment_sde (base moments, +-40 N m, gSDE held for 2 s), with each update's epochs stopped once its approximate KL passes 0.075

v2_ppo_reduced3_rate_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBotRate-v2
  description: as v2_ppo_reduced3_rate_sde (legs 1, 5, 9, target rates, gSDE held for 2 s), with each update's epochs stopped once its approximate KL passes 0.075
  env_kwargs: {actuated_legs: 3}

# a coupling the thesis robot does not have: its basal springs pass no moment to a passive leg
v2_ppo_reduced3_torsion_rate_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBotRate-v2
  description: as v2_ppo_reduced3_rate_sde_kl (legs 1, 5, 9, target rates), with torsion springs of 20 N m/rad between neighbouring legs' basal angles (springs.torsion, not in the thesis), through which the driven legs turn the passive ones
  env_kwargs: {actuated_legs: 3, config_overrides: {springs.torsion: 20.0}}

v2_ppo_reduced3_torsion50_rate_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBotRate-v2
  description: as v2_ppo_reduced3_torsion_rate_sde_kl (legs 1, 5, 9, target rates), with stiffer torsion springs of 50 N m/rad, where the thesis controller's wave order is 0.98
  env_kwargs: {actuated_legs: 3, config_overrides: {springs.torsion: 50.0}}

v2_ppo_reduced3_torsion50_moment_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBotReduced-v2
  description: as v2_ppo_reduced3_moment_sde_kl (legs 1, 5, 9, base moments), with the 50 N m/rad basal torsion springs of v2_ppo_reduced3_torsion50_rate_sde_kl
  env_kwargs: {config_overrides: {springs.torsion: 50.0}}

v2_ppo_reduced5_rate_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBotRate-v2
  description: as v2_ppo_reduced5_rate_sde (legs 1, 3, 5, 7, 9, target rates, gSDE held for 2 s), with each update's epochs stopped once its approximate KL passes 0.075
  env_kwargs: {actuated_legs: 5}

v2_ppo_reduced3_moment_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBotReduced-v2
  description: as v2_ppo_reduced3_moment_sde (legs 1, 5, 9, base moments, gSDE held for 2 s), with each update's epochs stopped once its approximate KL passes 0.075

v2_ppo_reduced5_moment_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBot-v2
  description: legs 1, 3, 5, 7, 9 by base moments (+-40 N m), the other four passive on the basal springs; gSDE held for 2 s, each update's epochs stopped once its approximate KL passes 0.075
  env_kwargs: {actuated_legs: 5}

v2_ppo_energy_rate_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBotRate-v2
  description: as v2_ppo_energy_rate_sde (reward = speed - 0.01 x actuation power, gSDE held for 2 s), with each update's epochs stopped once its approximate KL passes 0.075
  env_kwargs: {ctrl_cost_weight: 0.01}

v2_ppo_shear_sde_kl:
  <<: *v2_sde_kl
  env: CiliaBotShear-v2
  description: as v2_ppo_shear_sde (internal shear densities only, gSDE held for 2 s), with each update's epochs stopped once its approximate KL passes 0.075

# residual policy learning (agents/residual.py): PPO's action corrects the thesis controller's,
# clip(-0.5 + a, -1, 1), so training starts from its travelling wave instead of from rest; the
# env and reward are unchanged, the hyperparameters are _v2_sde_kl's
_v2_residual: &v2_residual
  <<: *v2_sde_kl
  residual: {policy: thesis, policy_kwargs: {omega: 0.5}, scale: 1.0}

v2_ppo_reduced3_torsion50_rate_residual:
  <<: *v2_residual
  env: CiliaBotRate-v2
  description: as v2_ppo_reduced3_torsion50_rate_sde_kl (legs 1, 5, 9, target rates, 50 N m/rad torsion springs), PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: 3, config_overrides: {springs.torsion: 50.0}}

v2_ppo_full_rate_residual:
  <<: *v2_residual
  env: CiliaBotRate-v2
  description: as v2_ppo_full_rate_sde_kl (all 9 legs, target rates), PPO learning a residual on the thesis controller

# the moment target's bar is a constant -40 N m on every leg (docs/agents.md): the residual starts
# there; at scale 2 the sum clip(-1 + 2 a, -1, 1) still reaches every action
v2_ppo_full_moment_residual_bar:
  <<: *v2_residual
  env: CiliaBot-v2
  description: all 9 legs by base moments (+-40 N m), PPO learning a residual on the open-loop bar, a constant -40 N m on every leg
  residual: {policy: constant, policy_kwargs: {action: -1.0}, scale: 2.0}

v2_ppo_energy_rate_residual:
  <<: *v2_residual
  env: CiliaBotRate-v2
  description: as v2_ppo_energy_rate_sde_kl (reward = speed - 0.01 x actuation power), PPO learning a residual on the thesis controller
  env_kwargs: {ctrl_cost_weight: 0.01}

# gSDE at log_std_init=-2 explores with an action std of ~0.66, whose power costs more than the
# gait's own: the exploring episodes return about -70 where the thesis gait returns 67.8
# (agents/results/energy_landscape.md); at -4 the action std is ~0.09
v2_ppo_energy_rate_residual_lowstd:
  <<: *v2_residual
  env: CiliaBotRate-v2
  description: as v2_ppo_energy_rate_residual (reward = speed - 0.01 x actuation power, a residual on the thesis controller), exploring with an initial action std of ~0.09 instead of ~0.66
  env_kwargs: {ctrl_cost_weight: 0.01}
  policy_kwargs: "dict(log_std_init=-4, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

# at log_std_init=-4 the KL bound stopped most updates within their first two epochs, and the
# exploring return still fell (agents/results/energy_landscape.md): updates from 4x the
# samples, with a 5x smaller KL bound and a 3x smaller step
v2_ppo_energy_rate_residual_small_updates:
  <<: *v2_residual
  env: CiliaBotRate-v2
  description: as v2_ppo_energy_rate_residual_lowstd (reward = speed - 0.01 x actuation power, a residual on the thesis controller, initial action std ~0.09), with 8,192 samples per update, target_kl 0.01 and learning rate 1e-4
  env_kwargs: {ctrl_cost_weight: 0.01}
  policy_kwargs: "dict(log_std_init=-4, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  n_steps: 512
  batch_size: 1024
  target_kl: 0.01
  learning_rate: !!float 1e-4

# with small updates the exploring return still drifted down: plain Gaussian noise, redrawn at
# every step, asks whether gSDE's held noise (a hidden state PPO's gradient does not model) is the cause
v2_ppo_energy_rate_residual_gaussian: &v2_energy_gaussian
  <<: *v2_residual
  env: CiliaBotRate-v2
  description: as v2_ppo_energy_rate_residual_small_updates (reward = speed - 0.01 x actuation power, a residual on the thesis controller, 8,192 samples per update, target_kl 0.01, learning rate 1e-4), exploring with independent Gaussian noise of std 0.09 at every step instead of gSDE
  env_kwargs: {ctrl_cost_weight: 0.01}
  use_sde: false
  policy_kwargs: "dict(log_std_init=-2.4, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  n_steps: 512
  batch_size: 1024
  target_kl: 0.01
  learning_rate: !!float 1e-4

# the thesis controller's return under this reward is not smooth in omega (docs/agents.md): 0.52 rad/s
# returns 72.4 where 0.5 returns 67.8, and the residual from 0.5 did not find it in 150k steps
v2_ppo_energy_rate_residual_w052_gaussian: &v2_energy_w052
  <<: *v2_energy_gaussian
  description: as v2_ppo_energy_rate_residual_gaussian (reward = speed - 0.01 x actuation power, per-step Gaussian noise, small updates), PPO learning a residual on the thesis controller at omega = 0.52 rad/s, the best return of its omega sweep, instead of 0.5
  residual: {policy: thesis, policy_kwargs: {omega: 0.52}, scale: 1.0}

# per-step noise of std 0.09 costs the exploring episodes much of the gait's return, so PPO
# improves a noise-smoothed return whose best gait need not be the best deterministic one
# (docs/agents.md); a third of that std (log_std_init -3.5: 0.030)
v2_ppo_energy_rate_residual_w052_lowstd_gaussian:
  <<: *v2_energy_w052
  description: as v2_ppo_energy_rate_residual_w052_gaussian (reward = speed - 0.01 x actuation power, per-step Gaussian noise, small updates, a residual on the thesis controller at omega = 0.52 rad/s), exploring with a noise std of 0.030 instead of 0.09
  policy_kwargs: "dict(log_std_init=-3.5, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

# the best trial of the first Optuna search on the study above
# (agents/results/optimize_v2_ppo_energy_rate_residual_w052_gaussian.md, trials 4 and 10): a
# smaller learning rate on shorter rollouts, with looser KL stops (its gae_lambda, clip_range and
# n_epochs are the base's)
v2_ppo_energy_rate_residual_w052_tuned_gaussian:
  <<: *v2_energy_w052
  description: as v2_ppo_energy_rate_residual_w052_gaussian (reward = speed - 0.01 x actuation power, per-step Gaussian noise, a residual on the thesis controller at omega = 0.52 rad/s) with the best hyperparameters of its Optuna search
  learning_rate: !!float 2.85e-5
  n_steps: 64
  batch_size: 512
  gamma: 0.98
  ent_coef: !!float 1e-4
  target_kl: 0.1

# which legs to actuate (the thesis' open question), PPO beside agents.study --placements' thesis
# controller on the same legs: a residual on it, so each starts from that controller's gait.
# 11 placements, so a budget of 150k steps each, where the torsion50 residual's curves were flat
_v2_place_residual: &v2_place_residual
  <<: *v2_residual
  env: CiliaBotRate-v2
  n_timesteps: !!float 1.5e5

v2_ppo_place1_rear_rate_residual:
  <<: *v2_place_residual
  description: only leg 1 actuated (target rates, the rear placement of 1), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [0]}

v2_ppo_place1_centre_rate_residual:
  <<: *v2_place_residual
  description: only leg 5 actuated (target rates, the centre placement of 1), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [4]}

v2_ppo_place1_front_rate_residual:
  <<: *v2_place_residual
  description: only leg 9 actuated (target rates, the front placement of 1), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [8]}

v2_ppo_place2_rear_rate_residual:
  <<: *v2_place_residual
  description: only legs 1, 2 actuated (target rates, the rear placement of 2), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [0, 1]}

v2_ppo_place2_centre_rate_residual:
  <<: *v2_place_residual
  description: only legs 5, 6 actuated (target rates, the centre placement of 2), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [4, 5]}

v2_ppo_place2_spread_rate_residual:
  <<: *v2_place_residual
  description: only legs 1, 9 actuated (target rates, the spread placement of 2), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [0, 8]}

v2_ppo_place2_front_rate_residual:
  <<: *v2_place_residual
  description: only legs 8, 9 actuated (target rates, the front placement of 2), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [7, 8]}

v2_ppo_place3_rear_rate_residual:
  <<: *v2_place_residual
  description: only legs 1, 2, 3 actuated (target rates, the rear placement of 3), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [0, 1, 2]}

v2_ppo_place3_centre_rate_residual:
  <<: *v2_place_residual
  description: only legs 4, 5, 6 actuated (target rates, the centre placement of 3), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [3, 4, 5]}

v2_ppo_place3_spread_rate_residual:
  <<: *v2_place_residual
  description: only legs 1, 5, 9 actuated (target rates, the spread placement of 3), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [0, 4, 8]}

v2_ppo_place3_front_rate_residual:
  <<: *v2_place_residual
  description: only legs 7, 8, 9 actuated (target rates, the front placement of 3), the others passive, PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: [6, 7, 8]}

v2_ppo_reduced5_rate_residual:
  <<: *v2_place_residual
  description: as v2_ppo_reduced5_rate_sde_kl (legs 1, 3, 5, 7, 9, target rates), PPO learning a residual on the thesis controller
  env_kwargs: {actuated_legs: 5}

v2_ppo_reduced3_rate_sde:
  <<: *v2_sde
  env: CiliaBotRate-v2
  description: as v2_ppo_reduced3_rate (legs 1, 5, 9, target rates), with gSDE held for 2 s
  env_kwargs: {actuated_legs: 3}

v2_ppo_reduced5_rate_sde:
  <<: *v2_sde
  env: CiliaBotRate-v2
  description: as v2_ppo_reduced5_rate (legs 1, 3, 5, 7, 9, target rates), with gSDE held for 2 s
  env_kwargs: {actuated_legs: 5}

v2_ppo_reduced3_moment_sde:
  <<: *v2_sde
  env: CiliaBotReduced-v2
  description: as v2_ppo_reduced3_moment (legs 1, 5, 9, base moments), with gSDE held for 2 s

v2_ppo_energy_rate_sde:
  <<: *v2_sde
  env: CiliaBotRate-v2
  description: as v2_ppo_energy_rate (reward = speed - 0.01 x actuation power), with gSDE held for 2 s
  env_kwargs: {ctrl_cost_weight: 0.01}

v2_ppo_shear_sde:
  <<: *v2_sde
  env: CiliaBotShear-v2
  description: as v2_ppo_shear (internal shear densities only), with gSDE held for 2 s

# --- the -v0 wave (committed models in agents/models/): 2 envs in subprocesses, 4e4-2e5 steps
_v0: &v0
  <<: *ppo
  n_timesteps: !!float 2e5
  n_envs: 2
  n_steps: 512
  batch_size: 128

# control period 0.25 s: shorter rollouts, discount matched to the 5x longer step
_v0_dt025: &v0_dt025
  <<: *v0
  n_timesteps: !!float 4e4
  n_steps: 256
  batch_size: 64
  gamma: 0.95
  gae_lambda: 0.77

# the fast integrator setting of the v0 wave (velocity_error_time 1 s; docs/numerics.md
# gives its error per step)
_v0_fast: &v0_fast
  <<: *v0
  n_timesteps: !!float 1e5

ppo_full_rate:
  <<: *v0
  env: CiliaBotRate-v0
  description: all 9 legs actuated (target basal rates, P-law servo)

ppo_full_rate_sde:
  <<: *v0
  env: CiliaBotRate-v0
  description: as ppo_full_rate, PPO with state-dependent exploration (gSDE)
  use_sde: true
  sde_sample_freq: 8
  # gSDE's log_std scales the noise weights: -2 gives an action std of ~0.66 on 64 tanh features
  # (the thesis gait's states, agents/results/energy_landscape.md)
  policy_kwargs: "dict(log_std_init=-2, net_arch=dict(pi=[64, 64], vf=[64, 64]))"

ppo_full_rate_dt025:
  <<: *v0_dt025
  env: CiliaBotRate-v0
  description: as ppo_full_rate, control period 0.25 s
  env_kwargs: {control_dt: 0.25}

ppo_reduced3_rate:
  <<: *v0
  env: CiliaBotRate-v0
  description: only legs 1, 5, 9 actuated, the other six passive on the basal springs
  env_kwargs: {actuated_legs: 3}

ppo_reduced3_rate_dt025:
  <<: *v0_dt025
  env: CiliaBotRate-v0
  description: as ppo_reduced3_rate, control period 0.25 s
  env_kwargs: {actuated_legs: 3, control_dt: 0.25}

ppo_reduced5_rate:
  <<: *v0
  env: CiliaBotRate-v0
  description: legs 1, 3, 5, 7, 9 actuated, the other four passive on the basal springs
  env_kwargs: {actuated_legs: 5}

ppo_energy_rate:
  <<: *v0
  env: CiliaBotRate-v0
  description: all 9 legs, reward = speed - 0.01 x actuation power
  env_kwargs: {ctrl_cost_weight: 0.01}

ppo_full_moment:
  <<: *v0_fast
  env: CiliaBot-v0
  description: all 9 legs actuated by base moments (+-10 N m)
  env_kwargs: {velocity_error_time: 1.0, max_moment: 10.0}

ppo_reduced3_moment:
  <<: *v0_fast
  env: CiliaBotReduced-v0
  description: legs 1, 5, 9 actuated by base moments (+-10 N m), the others passive
  env_kwargs: {velocity_error_time: 1.0, max_moment: 10.0}

ppo_shear:
  <<: *v0_fast
  env: CiliaBotShear-v0
  description: internal shear densities only, no base moments
  env_kwargs: {velocity_error_time: 1.0}
