# Tuning attempt for ppo_full_rate.yaml: the same study with a control period of 0.25 s
# instead of 0.05 s. Why: the body takes 0.3 s (6 steps of 0.05 s) to reach its walking
# speed after the legs start turning (python -m benchmarks.rate_exploration), so white
# action noise at 0.05 s is mostly filtered out before it shows in the reward.
# gamma and gae_lambda are the baseline's per-second horizons (0.99^5, 0.95^5); n_steps
# 256 with batch 64 keeps 4 minibatches per update. An episode is 80 steps, so returns are
# 1/5 of the 0.05 s configs' for the same speed: compare speeds, not returns.
# rl-zoo3 format: python -m rl_zoo3.train --algo ppo --env CiliaBotRate-v0 --gym-packages cilia_gym -conf <this file>
CiliaBotRate-v0:
  n_timesteps: !!float 4e4
  env_kwargs:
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
