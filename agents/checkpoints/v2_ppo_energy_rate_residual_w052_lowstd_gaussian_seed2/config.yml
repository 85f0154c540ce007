v2_ppo_energy_rate_residual_w052_lowstd_gaussian:
  env: CiliaBotRate-v2
  policy: MlpPolicy
  normalize: true
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0001
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: dict(log_std_init=-3.5, net_arch=dict(pi=[64, 64], vf=[64, 64]))
  monitor_kwargs: dict(info_keywords=('distance_travelled', 'total_actuation_work'))
  n_timesteps: 1000000.0
  n_envs: 16
  n_steps: 512
  batch_size: 1024
  use_sde: false
  sde_sample_freq: 40
  target_kl: 0.01
  residual:
    policy: thesis
    policy_kwargs:
      omega: 0.52
    scale: 1.0
  description: as v2_ppo_energy_rate_residual_w052_gaussian (reward = speed - 0.01
    x actuation power, per-step Gaussian noise, small updates, a residual on the thesis
    controller at omega = 0.52 rad/s), exploring with a noise std of 0.030 instead
    of 0.09
  env_kwargs:
    ctrl_cost_weight: 0.01
