# hgg train run config (block used, from zoo_configs/ablations/r26_v3_avg.yml)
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
      speed_bonus: 5.0
      speed_sigma_mps: 50.0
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
# # Round-26 recipe 'r26_v3_avg': round 17's r17_avg (checks fly the average of the weights), trained unchanged, with the fifth
# # validation condition Val-Range6750-PV7 (6750 km and a 7 % lift/drag/density spread at once)
# # in its checks, so that checkpoint choice and the recipe rule read it too. Round 26 reruns the
# # two leading recipes of the rule (r7_speed first; r17_avg second, tied on every key but the
# # mean validation) on fresh seeds 5, 6 and 7, which no earlier round ran and whose test rows
# # nobody has read: the four earlier conditions had stopped telling them apart
# # (docs/rounds/validation.md, "What the validation conditions can and cannot see"). Fixed, with the
# # condition, before its first run.
# #   hgg study --config zoo_configs/ablations/r26_v3_avg.yml --seeds 5 --episodes 2000 \
# #       --out /tmp/r26_v3_avg_s5 --runs-dir runs/round26 --jobs 1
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
#     overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 5.0, speed_sigma_mps: 50.0}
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
