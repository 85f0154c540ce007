# Study: under-actuation with direct base moments: CiliaBotReduced-v0 actuates legs 1, 5
# and 9 only (M0 = action * 10 N m, as in ppo_full_moment.yaml); compare with
# ppo_reduced3_rate.yaml (same legs, rate control) and ppo_full_moment.yaml (all legs).
# rl-zoo3 format: python -m rl_zoo3.train --algo ppo --env CiliaBotReduced-v0 --gym-packages cilia_gym -conf <this file>
CiliaBotReduced-v0:
  n_timesteps: !!float 1e5
  # The fast integrator setting (see the README's transition-error tables: one step's
  # body error up to ~3 % (moments) / ~14 % (shear) of its motion instead of <= 0.3 %)
  env_kwargs:
    velocity_error_time: 1.0
    max_moment: 10.0
  n_envs: 2
  policy: 'MlpPolicy'
  normalize: true
  n_steps: 512
  batch_size: 128
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  # log_std_init=-1 (action std 0.37): with std 1, base-moment actions mostly saturate at +-1
  policy_kwargs: "dict(log_std_init=-1, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  monitor_kwargs: "dict(info_keywords=('distance_travelled', 'total_actuation_work'))"
