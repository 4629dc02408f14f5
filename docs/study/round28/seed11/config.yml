# hgg train run config (block used, from zoo_configs/ablations/r28_range_spread.yml)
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
      range_spread_m:
      - -1000000.0
      - 1000000.0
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
# # Round-28 candidate 'r28_range_spread' (issue 25): r27_speed_wide trained over initial ranges
# # drawn per episode from 7000-9000 km (8000 km +- 1000 km) instead of 8000 km alone. Short's
# # failures under r27 (seed 11: 23 of 2000) are not grazes of a limit: the vehicle dives, loses
# # its energy and lands 200-1400 km short, a state the fixed-range training never showed it. A
# # spread that stops at 7000 km keeps Short (6500 km) and Val-Range6750 outside the training
# # range, so both stay tests of generalisation. The spread slows the learning of precision: a
# # 4M-step pilot on seed 10 was still closing its miss at the end (check mean 87 -> 70 m over
# # the last 0.5M steps), so the run is 6M steps; everything else is round 27's. Study:
# #   hgg study --config zoo_configs/ablations/r28_range_spread.yml --seeds 10,...,17 \
# #       --episodes 2000 --out docs/study/round28 --runs-dir runs/round28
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
#     overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 10.0, speed_sigma_mps: 100.0,
#                 range_spread_m: [-1.0e+6, 1.0e+6]}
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
