# SAC with the history wrapper (icub_collab_env.wrappers.HistoryWrapper), keyed by env id
# (rl-baselines3-zoo style). Keys n_envs, n_timesteps, policy, normalize, wrapper_kwargs,
# env_kwargs, vec_env are read by scripts/train_rl.py; the others go to SAC(...).
defaults: &defaults
  n_envs: 1
  n_timesteps: 2.0e5
  policy: MlpPolicy
  normalize: {norm_obs: true, norm_reward: false}
  wrapper_kwargs: {window: 8, stride: 5}
  buffer_size: 200000
  learning_starts: 2000
  batch_size: 256
  learning_rate: 3.0e-4
  gamma: 0.98
  tau: 0.005
  train_freq: 2
  gradient_steps: 1
  ent_coef: auto
  policy_kwargs: {net_arch: [128, 128]}

icub_collab_env/Heights-v0:
  <<: *defaults

icub_collab_env/Heights-v1:
  <<: *defaults

icub_collab_env/FLT-v0:
  <<: *defaults

icub_collab_env/FLT-v1:
  <<: *defaults

icub_collab_env/Heights-v2:
  <<: *defaults

icub_collab_env/FLT-v2:
  <<: *defaults

icub_collab_env/Heights-v3:
  <<: *defaults

icub_collab_env/FLT-v3:
  <<: *defaults
