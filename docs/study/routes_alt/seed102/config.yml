# hgg train run config (block used, from zoo_configs/ablations/routes_alt.yml)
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
      features_dim: 90
    share_features_extractor: false
    lstm_hidden_size: 42
    critic_hidden_size: 21
    net_arch:
      pi:
      - 20
      vf:
      - 5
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
      alt_bonus: 10.0
      alt_sigma_m: 500.0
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
# # Route recipe, fourth try 'routes_alt' (issue 22, docs/routes.md): routes_reach with a graded
# # terminal altitude term, 10 exp(-(h_err / 500 m)^2) on a hit (Reward.alt_bonus,
# # alt_sigma_m). The shipped route policy (routes_reach seed 102) misses Table 7's rows by 4-5
# # points, and 757 of its 766 failures there pass within 1 km of the target but more than 1 km
# # off its altitude, nearly all high; its successes too arrive a median 304 m high, against
# # about 60 m for the paper policy. Eq. 20 pays the same bonus at 0 m and at 999 m; the term
# # grades it, and 500 m keeps a slope out to the 1 km edge. Same seeds as routes_reach
# # (102-104), chosen by the route validation conditions only:
# #   hgg train --config zoo_configs/ablations/routes_alt.yml --seed N --runs-dir runs/routes_alt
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
#     features_extractor_kwargs: {features_dim: 90}
#     share_features_extractor: false
#     lstm_hidden_size: 42
#     critic_hidden_size: 21
#     net_arch:
#       pi: [20]
#       vf: [5]
#     activation_fn: tanh
#   env_kwargs:
#     scenario: Train-Routes-8%
#     overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 10.0, speed_sigma_mps: 100.0,
#                 velocity_error_frame: track, rotation_inputs: true,
#                 vref_through_start: true, vref_decay_s: 200.0,
#                 target_within_reach: true,
#                 alt_bonus: 10.0, alt_sigma_m: 500.0}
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
