# hgg train run config (block used, from zoo_configs/ablations/r27_speed_wide.yml)
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 4000000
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
    scenario: Optim
    overrides:
      miss_bonus: 10.0
      miss_sigma_m: 150.0
      speed_bonus: 10.0
      speed_sigma_mps: 100.0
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
      eval_freq: 250000
      n_episodes: 500
      seed: 1000000
      validation:
      - Val-Range7000
      - Val-PV7
      - Val-Divert0.7-600
      - Val-Range6750
      - Val-Range6750-PV7
      val_episodes: 500
      keep_checks: true
      speed_bar_mps: 44.0
      average:
        decay: 0.95
        after_steps: 1000000
  - callbacks.monitor.ScenarioMonitorCallback:
      scenarios:
      - Short
      - PV=10
      - Divert=1.0-480
      eval_freq: 250000
      n_episodes: 200

# --- source file ---
# # Round-27 candidate 'r27_speed_wide' (issue 25): r26_v3_avg with a wider and heavier graded
# # terminal speed term, 10 exp(-(dV / 100 m/s)^2) instead of 5 exp(-(dV / 50 m/s)^2). The
# # narrow term pays 0.15 at 94 m/s and has almost no slope there (0.011 per m/s), so a run whose
# # checks all arrive 90-120 m/s slow is not pulled back; the wide one pays 4.1 there with a
# # slope of 0.078 per m/s, and still 8.2 at 44 m/s (the paper's bar). Everything else is round
# # 26's. A pilot on fresh seeds (none of 0-9), chosen by the Optim checks and hgg's validation
# # conditions only:
# #   hgg study --config zoo_configs/ablations/r27_speed_wide.yml --seeds 10,11 --episodes 2000 \
# #       --out docs/study/round27 --runs-dir runs/round27
# # Exponent numbers need a dot and a signed exponent (1.0e-3).
# hgg/HypersonicGlide-v0:
#   n_envs: 64
#   n_timesteps: 4000000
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
#     scenario: Optim
#     overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 10.0, speed_sigma_mps: 100.0}
#   callback:
#   - callbacks.episode_stats.EpisodeStatsCallback
#   - callbacks.truncated_bptt.TruncatedBPTTCallback: {max_length: 16}
#   - callbacks.kl_servo.KLServoCallback: {kl_target: 0.02, lr_factor_max: 1.0}
#   - callbacks.freeze_norm.FreezeNormalizationCallback: {after_steps: 500000}
#   - callbacks.evaluation.DeterministicEvalCallback:
#       eval_freq: 250000
#       n_episodes: 500
#       seed: 1000000
#       validation: [Val-Range7000, Val-PV7, Val-Divert0.7-600, Val-Range6750,
#                    Val-Range6750-PV7]
#       val_episodes: 500
#       keep_checks: true
#       speed_bar_mps: 44.0
#       average: {decay: 0.95, after_steps: 1000000}
#   - callbacks.monitor.ScenarioMonitorCallback:
#       scenarios: [Short, PV=10, Divert=1.0-480]
#       eval_freq: 250000
#       n_episodes: 200
