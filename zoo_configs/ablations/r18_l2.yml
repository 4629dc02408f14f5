# Round-18 recipe 'r18_l2': the main recipe (r7_speed) with an L2 penalty on the weights: Adam's
# weight_decay 1e-4 (added to each gradient as 1e-4 x the weight; it covers every parameter,
# the action log-std included, which it pulls gently toward a standard deviation of 1). eps stays
# SB3's 1e-5, which giving optimizer_kwargs would otherwise drop. The lead: the validation
# condition lost most often over rounds 13-17 is Val-PV7 (7 % lift, drag and density error):
# the policy's response to a model it was not trained on. A penalty that keeps the weights
# small keeps the policy a smoother function of its inputs, one of the regularisers found to
# help RL policies generalise (Cobbe et al. 2019). Chosen from checks and validation conditions
# only; fixed before its first run.
#   hgg study --config zoo_configs/ablations/r18_l2.yml --seeds 0,1,2 --episodes 2000 \
#       --out /tmp/r18_l2 --runs-dir runs/round18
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
    optimizer_kwargs: {eps: 1.0e-5, weight_decay: 1.0e-4}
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
