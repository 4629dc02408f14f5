# hgg train run config (block used, from zoo_configs/ablations/r37_harsh_half.yml)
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
      vref_through_start: true
      vref_decay_s: 200.0
  vec_env_wrapper:
  - hgg.envs.mix.ScenarioMix:
      mix:
      - scenario: Optim
        envs: 32
        overrides:
          fail_prob: 1.0
          fail_bias:
          - -0.4
          - 0.0
          lift_var: 0.05
          drag_var: 0.05
          density_var: 0.05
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
# # Round 37 'r37_harsh_half' (issue 25): r34_harsh_mix with half of its envs (32 of 64) drawing
# # the harsh episodes instead of a quarter: both actuators failed in every episode to a gain
# # of 0.6-1.0, lift, drag and density spread 5 %. Round 34's quarter cut PV=10's losses (9 to
# # 2 of 16,000 over eight seeds) and Short's violations (12 to 7) but not Short's losses (6 and
# # 6); this round asks whether more of the same moves Short's tail too, at the cost of fewer
# # nominal flights per rollout. Checks, validation conditions and the rule are unchanged;
# # seeds 10-17:
# #   hgg study --config zoo_configs/ablations/r37_harsh_half.yml --seeds 10-17 \
# #       --episodes 2000 --out docs/study/round37 --runs-dir runs/round37 --jobs 2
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
#                 range_spread_m: [-1.0e+6, 1.0e+6],
#                 vref_through_start: true, vref_decay_s: 200.0}
#   vec_env_wrapper:
#   - hgg.envs.mix.ScenarioMix:
#       mix:
#       - scenario: Optim
#         envs: 32
#         overrides: {fail_prob: 1.0, fail_bias: [-0.4, 0.0], lift_var: 0.05, drag_var: 0.05,
#                     density_var: 0.05}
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
