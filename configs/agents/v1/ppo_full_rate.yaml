# Study (CiliaBot-v1 wave): all 9 legs, the action is each leg's target basal rate
# (omega_i = action_i * 1 rad/s) tracked by the thesis P-law inside the integrator, on the
# -v1 dynamics. 16 robots in the native batched env (one process, both cores); 1e6 steps.
# The thesis controller walks ~0.4 m/s here (python -m benchmarks.env_profiles).
CiliaBotRate-v1:
  n_timesteps: !!float 1e6
  n_envs: 16
  policy: 'MlpPolicy'
  normalize: true
  n_steps: 128
  batch_size: 256
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  ent_coef: 0.0
  clip_range: 0.2
  # log_std_init=-1 (action std 0.37): with std 1 the rate targets mostly saturate at +-1
  policy_kwargs: "dict(log_std_init=-1, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  monitor_kwargs: "dict(info_keywords=('distance_travelled', 'total_actuation_work'))"
