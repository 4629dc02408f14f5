# hgg train run config (block used, from zoo_configs/ablations/routes_r30.yml)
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
# # Route recipe, second try 'routes_r30' (issue 22, docs/routes.md): the shipped route recipe
# # (zoo_configs/ppo_lstm_routes.yml, built on round 26's main recipe) with what the main recipe
# # learnt since, rounds 27-30: the wider graded speed term, 10 exp(-(dV / 100 m/s)^2), and
# # Eq. 18a's profile scaled to start at the initial speed and returning to the paper's with a
# # 200 s time constant (on a route its range is the route's length). The shipped route policy's
# # validation failures are mostly mid-flight losses of control after its speed has drifted
# # 300-800 m/s above the profile (docs/routes.md); the main recipe's failures of that kind
# # fell with these settings. Same seeds as the shipped route study (102-104), chosen by the
# # route validation conditions only:
# #   hgg study --config zoo_configs/ablations/routes_r30.yml --seeds 102,103,104 \
# #       --episodes 2000 --out docs/study/routes_r30 --runs-dir runs/routes_r30 --jobs 2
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
#                 vref_through_start: true, vref_decay_s: 200.0}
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
