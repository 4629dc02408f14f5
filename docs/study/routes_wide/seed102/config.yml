# hgg train run config (block used, from zoo_configs/ablations/routes_wide.yml)
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 8000000
  policy: hgg.learn.policies.FusedLstmPolicy
  normalize:
    norm_obs: true
    norm_reward: true
  n_steps: 256
  batch_size: 4096
  n_epochs: 10
  learning_rate: lin_1.5e-3
  clip_range: 0.2
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.01
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs:
    features_extractor_class: hgg.learn.policies.TanhMlpFeatures
    features_extractor_kwargs:
      features_dim: 180
    share_features_extractor: false
    lstm_hidden_size: 84
    critic_hidden_size: 42
    net_arch:
      pi:
      - 40
      vf:
      - 10
    activation_fn: tanh
  env_kwargs:
    scenario: Train-Routes-8%
    overrides:
      miss_bonus: 10.0
      miss_sigma_m: 150.0
      speed_bonus: 10.0
      speed_sigma_mps: 100.0
      velocity_error_frame: track
      rotation_inputs: true
      vref_through_start: true
      vref_decay_s: 200.0
      target_within_reach: true
  callback:
  - callbacks.episode_stats.EpisodeStatsCallback
  - callbacks.truncated_bptt.TruncatedBPTTCallback:
      max_length: 16
  - callbacks.kl_servo.KLServoCallback:
      kl_target: 0.02
      lr_factor_max: 1.0
  - callbacks.freeze_norm.FreezeNormalizationCallback:
      after_steps: 500000
  - callbacks.evaluation.DeterministicEvalCallback:
      eval_freq: 500000
      n_episodes: 500
      seed: 1000000
      validation:
      - Val-Lateral-6%
      - Val-NFZ
      - Val-Global
      - Val-Range6750
      val_episodes: 300
      keep_checks: true
      speed_bar_mps: 44.0
      average:
        decay: 0.95
        after_steps: 1000000

# --- source file ---
# # Route recipe, fifth try 'routes_wide' (issue 22, docs/routes.md): routes_reach with every width
# # of the network doubled (features 180, policy LSTM 84 -> 40, value LSTM 42 -> 10). The route
# # policy flies the great circle, lateral waypoints, zones and the globe with the paper's
# # Table 5 widths; a graded altitude term (routes_alt) moved success from the zones to the
# # great circle and back, as if the network could not hold both. The route policy is beyond
# # the paper, so its network is free to grow. Same seeds as routes_reach (102-104), chosen by
# # the route validation conditions only:
# #   hgg train --config zoo_configs/ablations/routes_wide.yml --seed N --runs-dir runs/routes_wide
# # Exponent numbers need a dot and a signed exponent (1.0e-3).
# hgg/HypersonicGlide-v0:
#   n_envs: 64
#   n_timesteps: 8000000
#   policy: hgg.learn.policies.FusedLstmPolicy
#   normalize: {norm_obs: true, norm_reward: true}
#   n_steps: 256
#   batch_size: 4096
#   n_epochs: 10
#   learning_rate: lin_1.5e-3
#   clip_range: 0.2
#   gamma: 0.99
#   gae_lambda: 0.95
#   ent_coef: 0.01
#   vf_coef: 0.5
#   max_grad_norm: 0.5
#   policy_kwargs:
#     features_extractor_class: hgg.learn.policies.TanhMlpFeatures
#     features_extractor_kwargs: {features_dim: 180}
#     share_features_extractor: false
#     lstm_hidden_size: 84
#     critic_hidden_size: 42
#     net_arch:
#       pi: [40]
#       vf: [10]
#     activation_fn: tanh
#   env_kwargs:
#     scenario: Train-Routes-8%
#     overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 10.0, speed_sigma_mps: 100.0,
#                 velocity_error_frame: track, rotation_inputs: true,
#                 vref_through_start: true, vref_decay_s: 200.0,
#                 target_within_reach: true}
#   callback:
#   - callbacks.episode_stats.EpisodeStatsCallback
#   - callbacks.truncated_bptt.TruncatedBPTTCallback: {max_length: 16}
#   - callbacks.kl_servo.KLServoCallback: {kl_target: 0.02, lr_factor_max: 1.0}
#   - callbacks.freeze_norm.FreezeNormalizationCallback: {after_steps: 500000}
#   - callbacks.evaluation.DeterministicEvalCallback:
#       eval_freq: 500000
#       n_episodes: 500
#       seed: 1000000
#       validation: [Val-Lateral-6%, Val-NFZ, Val-Global, Val-Range6750]
#       val_episodes: 300
#       keep_checks: true
#       speed_bar_mps: 44.0
#       average: {decay: 0.95, after_steps: 1000000}
