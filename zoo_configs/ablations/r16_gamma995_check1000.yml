# Round-16 recipe 'r16_gamma995_check1000': round 13's r13_gamma995 (the main recipe with the
# discount 0.995) with checks twice as long: 1000 Optim episodes and 1000 of each validation
# condition per check instead of 500. Same training; a different rule for choosing among its
# checks, fixed here before its first run. Chosen from validation figures only: the kept checks'
# validation over the study's 2000 episodes reads lower than over the checks' 500 (r7_rot: 100 %
# at almost every check, 99.60-99.95 % in the study), and round 13's ranking was decided by one
# validation episode in 2000. A longer check costs about twice the check time.
#   hgg study --config zoo_configs/ablations/r16_gamma995_check1000.yml \
#       --seeds 0,1,2 --episodes 2000 --out docs/study/round16 --runs-dir runs/round16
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
  gamma: 0.995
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
    overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 5.0, speed_sigma_mps: 50.0}
  callback:
  - callbacks.episode_stats.EpisodeStatsCallback
  - callbacks.truncated_bptt.TruncatedBPTTCallback: {max_length: 16}
  - callbacks.kl_servo.KLServoCallback: {kl_target: 0.02, lr_factor_max: 1.0}
  - callbacks.freeze_norm.FreezeNormalizationCallback: {after_steps: 500000}
  - callbacks.evaluation.DeterministicEvalCallback:
      eval_freq: 250000
      n_episodes: 1000
      seed: 1000000
      validation: [Val-Range7000, Val-PV7, Val-Divert0.7-600, Val-Range6750]
      val_episodes: 1000
      keep_checks: true
      speed_bar_mps: 44.0
  - callbacks.monitor.ScenarioMonitorCallback:
      scenarios: [Short, PV=10, Divert=1.0-480]
      eval_freq: 250000
      n_episodes: 200
