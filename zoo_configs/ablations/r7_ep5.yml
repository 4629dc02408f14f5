# Round-7 recipe 'r7_ep5': the main recipe under round 7's rule (r7_speed) with 5 epochs per
# rollout instead of 10. The update is about 70 % of a run's time on this machine (cProfile of
# 98k steps: 19 s of 27 in RecurrentPPO.train), so halving the passes over each rollout makes an
# env step about a third cheaper; the question is whether the policy then needs fewer than 1.5
# times the env steps to reach the Optim bar, which would bring the time to the bar (issue 12:
# 5 min on one core) within reach on more seeds. Fixed before its first run.
#   hgg study --config zoo_configs/ablations/r7_speed.yml --config zoo_configs/ablations/r7_ent003.yml \
#       --config zoo_configs/ablations/r7_track_rot.yml --config zoo_configs/ablations/r7_rot.yml \
#       --config zoo_configs/ablations/r7_ep5.yml --seeds 0,1,2 --episodes 2000 \
#       --out docs/study/round7 --runs-dir runs/round7
# Exponent numbers need a dot and a signed exponent (1.0e-3).
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 4000000
  policy: hgg.learn.policies.FusedLstmPolicy
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 256
  batch_size: 4096
  n_epochs: 5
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
