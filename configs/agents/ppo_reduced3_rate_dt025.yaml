# ppo_reduced3_rate.yaml (only legs 1, 5 and 9 actuated, the other six passive on the basal
# springs) with the 0.25 s control period of ppo_full_rate_dt025.yaml, whose comments give
# the reasons and the rescaled horizons. Returns are per 80-step episode: compare speeds.
# rl-zoo3 format: python -m rl_zoo3.train --algo ppo --env CiliaBotRate-v0 --gym-packages cilia_gym -conf <this file>
CiliaBotRate-v0:
  n_timesteps: !!float 4e4
  env_kwargs:
    actuated_legs: 3
    control_dt: 0.25
  n_envs: 2
  policy: 'MlpPolicy'
  normalize: true
  n_steps: 256
  batch_size: 64
  n_epochs: 10
  gamma: 0.95
  gae_lambda: 0.77
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  # log_std_init=-1 (action std 0.37): with std 1, base-moment actions mostly saturate at +-1
  policy_kwargs: "dict(log_std_init=-1, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  monitor_kwargs: "dict(info_keywords=('distance_travelled', 'total_actuation_work'))"
