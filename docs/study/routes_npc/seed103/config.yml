# hgg train run config (block used, from zoo_configs/ablations/routes_npc.yml)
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
  vec_env_wrapper:
  - hgg.learn.teacher.TeacherReward:
      teacher: npc
      weight: 1.0
      width: 0.5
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
# # Route recipe 'routes_npc' (issue 22, docs/routes.md): routes_reach with the NPC as a teacher
# # inside the reward (hgg.learn.teacher.TeacherReward). At every step the NPC is asked what it
# # would command from the state the learner is in (it never flies), and the reward gains
# # 1.0 exp(-|a - a_NPC|^2 / 0.5^2) per step (actions in [-1, 1]^2; a penalty instead paid the
# # learner to end its episodes early, hgg/learn/teacher.py). The NPC flies the routes, zones and globe far
# # better than any route policy trained so far (docs/npc.md, docs/routes.md) and arrives on
# # altitude, where every route policy learnt from random weights arrives a few hundred metres
# # high; the dense signal is meant to carry both. The task reward is unchanged, so the policy
# # may depart from the teacher where that pays. Same seeds (102-104) and validation conditions
# # as routes_reach, chosen by them only:
# #   hgg train --config zoo_configs/ablations/routes_npc.yml --seed N --runs-dir runs/routes_npc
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
#                 target_within_reach: true}
#   vec_env_wrapper:
#   - hgg.learn.teacher.TeacherReward: {teacher: npc, weight: 1.0, width: 0.5}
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
