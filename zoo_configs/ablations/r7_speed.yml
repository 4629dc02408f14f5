# Round-7 recipe 'r7_speed': the main recipe r5_freeze_grade_4m, unchanged in training, under the
# rule of round 7: among checks at the Optim bar, those whose mean terminal speed error on the
# Optim check is within the paper's 44 m/s rank first (speed_bar_mps; callbacks.evaluation.
# selection_key). Round 5 kept 69-94 m/s checks on two seeds of five while later checks of one
# of them arrived at 19-28 m/s. The rule only chooses among checks, so training this file gives
# round 5's runs bit for bit; the study replays the rule on their kept checks
# (callbacks.evaluation.apply_rule, docs/rounds/round7.md). Fixed before any policy it
# chooses was flown on a test row.
#   hgg study --config zoo_configs/ablations/r7_speed.yml --config zoo_configs/ablations/r7_ent003.yml \
#       --seeds 0,1,2 --episodes 2000 --out docs/study/round7 --runs-dir runs/round7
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
    overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 5.0, speed_sigma_mps: 50.0}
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
