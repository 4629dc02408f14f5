# hgg train run config (block used, from zoo_configs/ablations/r33_gamma995.yml)
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 6000000
  policy: hgg.learn.policies.FusedLstmPolicy
  normalize:
    norm_obs: true
    norm_reward: true
  n_steps: 256
  batch_size: 4096
  n_epochs: 10
  learning_rate: lin_1.5e-3
  clip_range: 0.2
  gamma: 0.995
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
      range_spread_m:
      - -1000000.0
      - 1000000.0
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
# # Round 33 'r33_gamma995' (issue 25): r30_vref_decay with the discount raised from 0.99 to
# # 0.995. The tail rounds 30-32 leave (docs/rounds/round31.md) is flights that spend their
# # energy early, skip after the first pull-out and are lost on the second entry 400-900 s
# # later. At 0.99 the critic's horizon is about 100 guidance steps (a third of a flight), so a
# # decision whose cost comes at the second entry is barely credited; at 0.995 it is about 200.
# # Round 13 tried 0.995 on round 7's recipe (second by one validation episode, faster to the
# # bar); this is the first try on the recipe with the range spread and the scaled profile.
# # Seeds 10-17 as rounds 28-32, judged by the same rule (docs/rounds/round33.md):
# #   hgg study --config zoo_configs/ablations/r33_gamma995.yml --seeds 10-17 \
# #       --episodes 2000 --out docs/study/round33 --runs-dir runs/round33 --jobs 2
# # Exponent numbers need a dot and a signed exponent (1.0e+6).
# hgg/HypersonicGlide-v0:
#   n_envs: 64
#   n_timesteps: 6000000
#   policy: hgg.learn.policies.FusedLstmPolicy
#   normalize: {norm_obs: true, norm_reward: true}
#   n_steps: 256
#   batch_size: 4096
#   n_epochs: 10
#   learning_rate: lin_1.5e-3
#   clip_range: 0.2
#   gamma: 0.995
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
#     overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 10.0, speed_sigma_mps: 100.0,
#                 range_spread_m: [-1.0e+6, 1.0e+6],
#                 vref_through_start: true, vref_decay_s: 200.0}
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
