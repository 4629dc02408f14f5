# Round-6 recipe 'r6_track': r5_freeze_grade_4m (statistics frozen after 500k steps, graded
# terminal terms, 4M env steps) with the velocity error observed in the track frame
# (velocity_error_frame: track): along the reference track and to its left instead of east and
# north. Round 5's Short failures (docs/rounds/round5.md, "Where Short fails") start with headings
# more than 60 deg south of east, outside the +-52 deg that Optim's starts span, where the east
# and north components of the error take directions the policy never trained on; in the track
# frame the same error reads the same whichever way the flight points. Everything else,
# the validation conditions and the rule are round 5's; fixed before the first run.
#   hgg study --config zoo_configs/ablations/r5_freeze_grade_4m.yml --config zoo_configs/ablations/r6_track.yml \
#       --seeds 0,1,2 --episodes 2000 --out docs/study/round6 --runs-dir runs/round6
# Exponent numbers need a dot and a signed exponent (1.0e-3).
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 4000000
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
    scenario: Optim
    overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 5.0, speed_sigma_mps: 50.0,
                velocity_error_frame: track}
  callback:
  - callbacks.episode_stats.EpisodeStatsCallback
  - callbacks.truncated_bptt.TruncatedBPTTCallback: {max_length: 16}
  - callbacks.kl_servo.KLServoCallback: {kl_target: 0.02, lr_factor_max: 1.0}
  - callbacks.freeze_norm.FreezeNormalizationCallback: {after_steps: 500000}
  - callbacks.evaluation.DeterministicEvalCallback:
      eval_freq: 250000
      n_episodes: 500
      seed: 1000000
      validation: [Val-Range7000, Val-PV7, Val-Divert0.7-600, Val-Range6750]
      val_episodes: 500
      keep_checks: true
  - callbacks.monitor.ScenarioMonitorCallback:
      scenarios: [Short, PV=10, Divert=1.0-480]
      eval_freq: 250000
      n_episodes: 200
