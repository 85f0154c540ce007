v2_ppo_full_moment_sde_kl:
  env: CiliaBot-v2
  policy: MlpPolicy
  normalize: true
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 0.0003
  ent_coef: 0.0
  clip_range: 0.2
  policy_kwargs: dict(log_std_init=-2, net_arch=dict(pi=[64, 64], vf=[64, 64]))
  monitor_kwargs: dict(info_keywords=('distance_travelled', 'total_actuation_work'))
  n_timesteps: 1000000.0
  n_envs: 16
  n_steps: 128
  batch_size: 256
  use_sde: true
  sde_sample_freq: 40
  target_kl: 0.05
  description: as v2_ppo_full_moment_sde (base moments, +-40 N m, gSDE held for 2
    s), with each update's epochs stopped once its approximate KL passes 0.075
