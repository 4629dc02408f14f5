# Round-25 recipe 'r25_track_mirror': the main recipe r7_speed with the velocity error in the
# track frame (round 6's r6_track) and the mirror frame (round 23's r23_mirror) together. Each
# alone failed in a way the other addresses. Round 6's track frame removed the failures of
# steep starts but its seeds failed one-sidedly by hemisphere, a different hemisphere on each
# seed (docs/rounds/round6.md "What round 6 taught"; that reading came from a look at the Short test
# row and is said so there). Round 23's mirror frame makes a one-sided guess impossible (every
# track the policy sees is centred north), and its seed 1 failed on steep starts in its
# validation (Val-Range6750: 226 of 291 starts heading 30-52.5 deg north of east in the
# mirror frame), the failure the track frame removed. Fixed before its first run.
#   hgg study --config zoo_configs/ablations/r25_track_mirror.yml --seeds 0 --episodes 2000 \
#       --out /tmp/r25_track_mirror_s0 --runs-dir runs/round25 --jobs 1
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
                velocity_error_frame: track, mirror_frame: true}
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
      speed_bar_mps: 44.0
  - callbacks.monitor.ScenarioMonitorCallback:
      scenarios: [Short, PV=10, Divert=1.0-480]
      eval_freq: 250000
      n_episodes: 200
