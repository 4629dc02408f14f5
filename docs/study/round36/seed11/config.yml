# hgg train run config (block used, from zoo_configs/ablations/r36_teacher_harsh.yml)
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
        envs: 16
        overrides:
          fail_prob: 1.0
          fail_bias:
          - -0.4
          - 0.0
          lift_var: 0.05
          drag_var: 0.05
          density_var: 0.05
  - hgg.learn.teacher.TeacherReward:
      teacher: npc
      weight: 0.3
      width: 0.5
      first: 48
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
# # Round 36 'r36_teacher_harsh' (issue 25): r35_npc_teacher with the teacher kept to the harsh
# # quarter (envs 48-63, TeacherReward first: 48): those envs' steps pay
# # 0.3 exp(-|a - a_NPC|^2 / 0.5^2) beside the task reward, the other 48 envs learn from the
# # task reward alone, as in r34_harsh_mix. Round 35's teacher on every env put every
# # validation condition of every seed at 100 % but cost arrival speed on the nominal flights
# # (seed 16 at 56 m/s, docs/rounds/round35.md); the tail it was meant for lies in the harsh
# # draws (a weakened actuator, the aerodynamics off: round 31), so this round asks whether the
# # NPC's energy management can be taught there without touching the nominal arrival. Checks,
# # validation conditions and the rule are unchanged; seeds 10-17:
# #   hgg study --config zoo_configs/ablations/r36_teacher_harsh.yml --seeds 10-17 \
# #       --episodes 2000 --out docs/study/round36 --runs-dir runs/round36 --jobs 2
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
#         envs: 16
#         overrides: {fail_prob: 1.0, fail_bias: [-0.4, 0.0], lift_var: 0.05, drag_var: 0.05,
#                     density_var: 0.05}
#   - hgg.learn.teacher.TeacherReward: {teacher: npc, weight: 0.3, width: 0.5, first: 48}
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
