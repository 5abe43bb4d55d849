# ProMP agent configuration, keyed by env id (rl-baselines3-zoo style).
# `model`: keyword arguments of predictor.recognition.IntentionModel (fit_promps.py).
# `features`: observed quantities the model is fitted on and the agent feeds, in order.
# `agent`: keyword arguments of predictor.agent.ProMPAgent (evaluate.py).
# `references`: keyword arguments of the reference agents (evaluate.py).
defaults: &defaults
  features: [position]
  model:
    n_basis: 12
    noise: 1.0e-5
    duration_method: bayes
    onset_threshold: 0.005
    onset_prior: true
    relative_to_start: true
  agent:
    threshold: 0.9
    undecided: commit
    # end at the mean demonstrated end point of the recognised task (the targets are fixed
    # objects); "predicted" ends where the ProMP says this person would have stopped
    end_point: demos
    gain: 10.0
    recognise_every: 10
    sticky: false
    release: contact
  references:
    oracle: {speed_fraction: 0.8}
    extrapolate: {horizon: 0.5}
    nearest: {speed_fraction: 0.8}

icub_collab_env/Heights-v0:
  <<: *defaults

# v1 sections: model hyperparameters chosen on validation episodes of the v1 envs (episode
# seeds 50000-50299, disjoint from the evaluation seeds 10000+ and 100+), by the mean success
# at 30 and 40 % release over the variants listed in docs/results/agent/v1_validation.json
# (n_basis 8-16, noise 1e-6 to 1e-4, white or OU noise); sorting keeps the defaults, FLT-v1
# was revisited below.
icub_collab_env/Heights-v1:
  <<: *defaults
  model:
    n_basis: 12
    noise: 3.0e-6
    duration_method: bayes
    onset_threshold: 0.005
    onset_prior: true
    relative_to_start: true

icub_collab_env/FLT-v0:
  <<: *defaults

# FLT-v1 (issue 5, docs/results/agent/flt_v1_validation.json): chosen on validation episodes
# (seeds 50000+, 300 per release 0.2-0.6, two robustness sets) among 38 configurations: the
# wrist wrench as well (force noise 3 N^2, torques 0.03), an earlier onset (3 mm) and the
# duration up to the arrival (1 cm), which keep the front/left confusion of brisk people
# down (validation 94.3 / 96.0 / 98.7 / 99.7 / 100 % against 87.0 / 96.7 / 98.0 / 99.0 /
# 100 % for the defaults).
icub_collab_env/FLT-v1:
  <<: *defaults
  features: [position, wrench]
  model:
    n_basis: 12
    noise: [1.0e-5, 1.0e-5, 1.0e-5, 3.0, 3.0, 3.0, 0.03, 0.03, 0.03]
    duration_method: bayes
    onset_threshold: 0.003
    arrival_threshold: 0.01
    onset_prior: true
    relative_to_start: true

# Sorting: the drop gesture turns the hand, so the model also sees the palm quaternion
# (w x y z, 4 more dimensions) and the agent tracks the predicted orientation too.
icub_collab_env/Sorting-v0: &sorting
  <<: *defaults
  features: [position, quat]
  model:
    n_basis: 12
    noise: [1.0e-5, 1.0e-5, 1.0e-5, 1.0e-4, 1.0e-4, 1.0e-4, 1.0e-4]
    duration_method: bayes
    onset_threshold: 0.005
    onset_prior: true
    relative_to_start: true

icub_collab_env/Sorting-v1:
  <<: *sorting

# v2 sections (human calibration v2: recorded speed profiles and path shapes), chosen on
# validation episodes of the v2 envs (seeds 50000-50299, 300 per release, disjoint from the test
# seeds 10000+ and 100+) by the mean success at 30 and 40 % release over the variants in
# docs/results/agent/v2_validation.json (docs/results/agent/v2_validate.sh): heights M = 20,
# FLT M = 12, both with noise 3e-6, position only. Heights with the wrist wrench as well scored
# 81.3 / 91.0 % against 78.3 / 92.7 % (mean +0.65 points, within the validation noise) but
# made the main job's evaluation several times slower (1 episode/s against about 5 with the
# position alone, though on a busier machine), past its 10-minute budget, so it is not used.
# The transfer check (docs/results/agent/v2/transfer.sh) was run with the v1 choices (heights
# M = 12, noise 3e-6; FLT M = 12, noise 1e-5).
icub_collab_env/Heights-v2: &heights_v2
  <<: *defaults
  model:
    n_basis: 20
    noise: 3.0e-6
    duration_method: bayes
    onset_threshold: 0.005
    onset_prior: true
    relative_to_start: true

icub_collab_env/FLT-v2: &flt_v2
  <<: *defaults
  model:
    n_basis: 12
    noise: 3.0e-6
    duration_method: bayes
    onset_threshold: 0.005
    onset_prior: true
    relative_to_start: true

icub_collab_env/Sorting-v2:
  <<: *sorting

# v3 (calibration v3: the v2 person kept within the recorded ranges; 68-95 % of v3 episodes are
# the v2 episodes of the same seed): the v2 choices, carried over without a new validation.
icub_collab_env/Heights-v3:
  <<: *heights_v2

icub_collab_env/FLT-v3:
  <<: *flt_v2

# Sorting-v3 (the orientation reference projected back onto its 0.5 rad band instead of locked
# outside it; the v2 person, so the same demonstrations): the sorting configuration, unchanged.
icub_collab_env/Sorting-v3:
  <<: *sorting
