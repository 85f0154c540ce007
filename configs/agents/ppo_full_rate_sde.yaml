# Tuning attempt for ppo_full_rate.yaml: the same study and PPO settings, with generalized
# state-dependent exploration (gSDE, Raffin et al. 2022; rl-zoo3 uses it for the PyBullet
# locomotion tasks). Why: with white action noise at control_dt = 0.05 s the P-law servo
# moves a leg by ~0.37 rad/s x 0.05 s = 0.02 rad per step, too little for one step's noise
# to change the reward; gSDE holds its noise for sde_sample_freq steps and makes it a smooth
# function of the state, so exploration moves the legs coherently.
# rl-zoo3 format: python -m rl_zoo3.train --algo ppo --env CiliaBotRate-v0 --gym-packages cilia_gym -conf <this file>
CiliaBotRate-v0:
  n_timesteps: !!float 2e5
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
  use_sde: true
  sde_sample_freq: 8
  # gSDE's log_std scales the noise weights: -2 gives an action std of ~0.5 on 64 tanh features
  policy_kwargs: "dict(log_std_init=-2, net_arch=dict(pi=[64, 64], vf=[64, 64]))"
  monitor_kwargs: "dict(info_keywords=('distance_travelled', 'total_actuation_work'))"
