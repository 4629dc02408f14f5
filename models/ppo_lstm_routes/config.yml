# hgg train run config (block used, from zoo_configs/ppo_lstm_routes.yml)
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
      speed_bonus: 5.0
      speed_sigma_mps: 50.0
      velocity_error_frame: track
      rotation_inputs: true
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
# # The route policy (beyond the paper; issue 22, docs/routes.md): the shipped recipe
# # (zoo_configs/ablations/r26_v3_avg.yml: graded terminal miss and speed terms, frozen
# # statistics after 500k steps, weight-averaged checks) trained on Train-Routes instead of
# # Optim: the whole globe (start within +-70 deg, any bearing, 6000-9500 km) and, per episode,
# # a great circle, 0-3 lateral waypoints of up to 8 % of the range, or 0-2 no-fly zones
# # (Train-Routes-8%). The first run (seed 101, docs/study/routes/seed101) trained on
# # Train-Routes, whose waypoints of up to 28 % lie mostly beyond the 9.7 % the vehicle can fly
# # through at mid-route (docs/routes.md, reachability), with two validation conditions
# # beyond it as well; both were narrowed to what can be flown.
# # Observation: the velocity-field error along and across the track ("track" frame: the same
# # error reads the same on any bearing) and the Earth's rotation vector (rotation inputs: the
# # Coriolis and transport terms change with latitude and heading).
# # Checks fly Train-Routes-8% on the check seeds and the route validation conditions, never a
# # test row:
# #   hgg study --config zoo_configs/ppo_lstm_routes.yml --seeds 101,102,103 --episodes 2000 \
# #       --out docs/study/routes --runs-dir runs/routes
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
#     overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 5.0, speed_sigma_mps: 50.0,
#                 velocity_error_frame: track, rotation_inputs: true}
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
