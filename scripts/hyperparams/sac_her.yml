# SAC + hindsight experience replay on the goal-conditioned wrapper
# (icub_collab_env.wrappers.GoalConditionedWrapper): the UPPER BOUND, told the true goal point.
# Keyed by env id (rl-baselines3-zoo style); keys n_envs, n_timesteps, policy, normalize,
# wrapper_kwargs, env_kwargs, vec_env are read by scripts/train_rl.py, the others go to SAC(...).
defaults: &defaults
  n_envs: 1
  n_timesteps: 2.0e5
  policy: MultiInputPolicy
  normalize: {norm_obs: true, norm_reward: false}
  wrapper_kwargs: {reward_type: sparse}
  buffer_size: 200000
  learning_starts: 1000
  batch_size: 256
  learning_rate: 1.0e-3
  gamma: 0.95
  tau: 0.05
  train_freq: 2
  gradient_steps: 1
  ent_coef: auto
  replay_buffer_kwargs: {n_sampled_goal: 4, goal_selection_strategy: future}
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
