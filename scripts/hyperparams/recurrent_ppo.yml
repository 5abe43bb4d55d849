# RecurrentPPO (sb3-contrib, LSTM) on the raw observation: the policy builds its own memory of
# the guided part. Keyed by env id (rl-baselines3-zoo style); keys n_envs, n_timesteps, policy,
# normalize, wrapper_kwargs, env_kwargs, vec_env are read by scripts/train_rl.py, the others go
# to RecurrentPPO(...).
defaults: &defaults
  n_envs: 4
  n_timesteps: 1.0e6
  policy: MlpLstmPolicy
  normalize: {norm_obs: true, norm_reward: true, gamma: 0.99}
  n_steps: 256
  batch_size: 256
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: 3.0e-4
  clip_range: 0.2
  ent_coef: 0.0
  max_grad_norm: 0.5
  policy_kwargs: {net_arch: [64], lstm_hidden_size: 64, log_std_init: -0.5}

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
