# The route policy (beyond the paper; issue 22, docs/routes.md), trained on Train-Routes-8%:
# the whole globe (start within +-70 deg, any bearing, 6000-9500 km) and, per episode, a great
# circle, 0-3 lateral waypoints of up to 8 % of the range, or 0-2 no-fly zones; targets beyond
# the nominal glider's reach from the start on its heading are redrawn
# (Mission.target_within_reach: about a fifth of the globe's long westward targets, which no
# flight reaches and which so taught nothing). On top of the main recipe of round 26
# (graded terminal miss and speed terms, frozen statistics after 500k steps, weight-averaged
# checks) it has what the main recipe learnt in rounds 27-30: the wider speed term and Eq.
# 18a's profile scaled to start at the initial speed, returning to the paper's over 200 s.
# And it learns from the NPC inside the reward (hgg.learn.teacher.TeacherReward): at every
# step the NPC is asked what it would command from the learner's state, and the reward gains
# exp(-|a - a_NPC|^2 / 0.5^2). Hence it trains with hgg train only: the teacher reads the
# state of hgg's batched env.
# Its settings are those of zoo_configs/ablations/routes_npc.yml, chosen on 2026-12-24 over
# routes_reach (the route recipe before, without the teacher) and seven other route recipes
# by the route validation conditions alone, on seeds 102-104 (docs/routes.md).
# Observation: the velocity-field error along and across the track ("track" frame: the same
# error reads the same on any bearing) and the Earth's rotation vector (rotation inputs: the
# Coriolis and transport terms change with latitude and heading).
# Checks fly Train-Routes-8% (with the filter) on the check seeds and the route validation
# conditions (without it), never a test row:
#   hgg train --config zoo_configs/ppo_lstm_routes.yml --seed 102
# Exponent numbers need a dot and a signed exponent (1.0e-3).
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 8000000
  policy: hgg.learn.policies.FusedLstmPolicy
  normalize: {norm_obs: true, norm_reward: true}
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
    features_extractor_kwargs: {features_dim: 90}
    share_features_extractor: false
    lstm_hidden_size: 42
    critic_hidden_size: 21
    net_arch:
      pi: [20]
      vf: [5]
    activation_fn: tanh
  env_kwargs:
    scenario: Train-Routes-8%
    overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 10.0, speed_sigma_mps: 100.0,
                velocity_error_frame: track, rotation_inputs: true,
                vref_through_start: true, vref_decay_s: 200.0,
                target_within_reach: true}
  vec_env_wrapper:
  - hgg.learn.teacher.TeacherReward: {teacher: npc, weight: 1.0, width: 0.5}
  callback:
  - callbacks.episode_stats.EpisodeStatsCallback
  - callbacks.truncated_bptt.TruncatedBPTTCallback: {max_length: 16}
  - callbacks.kl_servo.KLServoCallback: {kl_target: 0.02, lr_factor_max: 1.0}
  - callbacks.freeze_norm.FreezeNormalizationCallback: {after_steps: 500000}
  - callbacks.evaluation.DeterministicEvalCallback:
      eval_freq: 500000
      n_episodes: 500
      seed: 1000000
      validation: [Val-Lateral-6%, Val-NFZ, Val-Global, Val-Range6750]
      val_episodes: 300
      keep_checks: true
      speed_bar_mps: 44.0
      average: {decay: 0.95, after_steps: 1000000}
