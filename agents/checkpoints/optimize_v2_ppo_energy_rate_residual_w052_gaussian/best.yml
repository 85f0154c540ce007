v2_ppo_energy_rate_residual_w052_gaussian:
  batch_size: 512
  clip_range: 0.2
  description: as v2_ppo_energy_rate_residual_gaussian (reward = speed - 0.01 x actuation
    power, per-step Gaussian noise, small updates), PPO learning a residual on the
    thesis controller at omega = 0.52 rad/s, the best return of its omega sweep, instead
    of 0.5
  ent_coef: 0.0001
  env: CiliaBotRate-v2
  env_kwargs:
    ctrl_cost_weight: 0.01
  gae_lambda: 0.95
  gamma: 0.98
  learning_rate: 2.8538621990587484e-05
  monitor_kwargs: dict(info_keywords=('distance_travelled', 'total_actuation_work'))
  n_envs: 16
  n_epochs: 10
  n_steps: 64
  n_timesteps: 1000000.0
  normalize: true
  policy: MlpPolicy
  policy_kwargs: dict(log_std_init=-2.4, net_arch=dict(pi=[64, 64], vf=[64, 64]))
  residual:
    policy: thesis
    policy_kwargs:
      omega: 0.52
    scale: 1.0
  sde_sample_freq: 40
  target_kl: 0.1
  use_sde: false
