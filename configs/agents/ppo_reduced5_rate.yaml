# Study: under-actuation with rate control, the second value of k. Legs 1, 3, 5, 7 and 9
# track target rates; the other four are passive (springs, contact, gravity). Between
# k = 3 and full actuation: how does speed and phase order grow with k?
# rl-zoo3 format: python -m rl_zoo3.train --algo ppo --env CiliaBotRate-v0 --gym-packages cilia_gym -conf <this file>
CiliaBotRate-v0:
  n_timesteps: !!float 2e5
  env_kwargs:
    actuated_legs: 5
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
