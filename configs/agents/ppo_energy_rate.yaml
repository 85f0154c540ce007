# Study: speed against energy. Rate control on all 9 legs with reward
# forward_velocity - ctrl_cost_weight * actuation power. The thesis gait spends ~460 J over
# 20 s (~23 W) to walk ~8 m (~0.4 m/s), so ctrl_cost_weight 0.01 puts its work penalty at
# ~0.23, comparable to its speed reward: PPO must trade speed for cost of transport.
# rl-zoo3 format: python -m rl_zoo3.train --algo ppo --env CiliaBotRate-v0 --gym-packages cilia_gym -conf <this file>
CiliaBotRate-v0:
  n_timesteps: !!float 2e5
  env_kwargs:
    ctrl_cost_weight: 0.01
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
