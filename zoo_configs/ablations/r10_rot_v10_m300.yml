# Round-10 recipe 'r10_rot_v10_m300': round 9's r9_rot_5m_v10 (rotation inputs, 5M env steps,
# doubled speed term, round 7's rule) with the graded miss term twice as wide:
# 10 exp(-(miss / 300 m)^2) on a hit instead of 150 m. Chosen from rounds 8 and 9's checks only:
# in each, one seed of three kept Optim check maxima of 250-1100 m and never reached the bar,
# misses where the 150 m term pays almost nothing (10 exp(-4) = 0.2 at 300 m) and so gives the
# policy little reason to pull them in. Fixed before its first run.
#   hgg study --config zoo_configs/ablations/r7_speed.yml --config zoo_configs/ablations/r10_rot_v10_m300.yml \
#       --seeds 0,1,2 --episodes 2000 --out docs/study/round10 --runs-dir runs/round10
# Exponent numbers need a dot and a signed exponent (1.0e-3).
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 5000000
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
    overrides: {miss_bonus: 10.0, miss_sigma_m: 300.0, speed_bonus: 10.0, speed_sigma_mps: 50.0,
                rotation_inputs: true}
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
