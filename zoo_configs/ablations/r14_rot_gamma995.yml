# Round-14 recipe 'r14_rot_gamma995': round 8's r8_rot_5m (the Earth's rotation as three more
# inputs, 5M env steps, round 7's rule) with the discount 0.995 instead of 0.99. Chosen from
# round 13's checks and validation conditions only: on the main recipe the discount 0.995
# brought every seed to the Optim bar at 2.26-2.51M steps (r7_speed: 1.75-3.26M) with check
# speed errors of 16-20 m/s, but its worst validation condition fell one episode short of
# r7_speed's (99.90 against 99.95 %); the rotation inputs gave the best validation of any
# recipe (round 8: all four conditions at 100 % on all three seeds) but reached the bar late
# (4.0-4.3M steps) or not at all. Fixed before its first run.
#   hgg study --config zoo_configs/ablations/r7_speed.yml --config zoo_configs/ablations/r14_rot_gamma995.yml \
#       --seeds 0,1,2 --episodes 2000 --out docs/study/round14 --runs-dir runs/round14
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
    overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 5.0, speed_sigma_mps: 50.0,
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
