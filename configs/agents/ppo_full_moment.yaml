# Study: can PPO find a gait when it sets the base moment of all 9 legs directly
# (M0_i = action_i * 10 N m, held over each 0.05 s step)? Compare with ZeroPolicy, the
# sampled P-law (ThesisPolicy in moment mode, which barely walks) and the rate-mode thesis
# gait. max_moment 10 N m is about the thesis controller's RMS moment (12 N m,
# python -m benchmarks.thesis_moments). Larger scales leave the range the integrator
# resolves at rtol 1e-2: under random +-20 N m one step's body error reaches 21 % of its
# motion with the fast option below (11 % without), against 2.8 % at +-10 N m
# (python -m benchmarks.transition_error --action-mode moment --max-moment 20 ...), and
# the env default, 50 N m held over a step, drives the legs out of the model's valid range.
# rl-zoo3 format: python -m rl_zoo3.train --algo ppo --env CiliaBot-v0 --gym-packages cilia_gym -conf <this file>
CiliaBot-v0:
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
