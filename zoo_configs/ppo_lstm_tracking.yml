# The adaptive tracking controller of the paper's Sec. V.C: exactly the set-up of
# ppo_lstm_optim_fullseq.yml (the first shipped guidance policy's, whole training sequences),
# but the reference velocity field is tabulated from that policy's own "Ideal" flight instead
# of Eqs. 15-18 (docs/tracking.md).
# Record the profile first, then train:
#   python -m hgg.experiments.tracking --out models/tracking/ideal_profile.npz
#   hgg train --config zoo_configs/ppo_lstm_tracking.yml --seed 1
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 8000000
  policy: hgg.learn.policies.FusedLstmPolicy
  # Adaptive observation scaling (running mean/variance, saved with the model) as Sec. III;
  # reward scaling as well.
  normalize: {norm_obs: true, norm_reward: true}
  # 64 envs x 256 steps = 16384 steps, about 60-80 episodes per rollout (paper: ~60).
  n_steps: 256
  batch_size: 4096
  n_epochs: 10
  learning_rate: lin_1.5e-3
  clip_range: 0.2
  gamma: 0.99
  gae_lambda: 0.95
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  # Table 5: policy 90 -> LSTM 42 -> 20, value 90 -> LSTM 21 -> 5, tanh.
  policy_kwargs:
    features_extractor_class: hgg.learn.policies.TanhMlpFeatures
    features_extractor_kwargs: {features_dim: 90}
    share_features_extractor: false
    lstm_hidden_size: 42
    critic_hidden_size: 21
    net_arch: {pi: [20], vf: [5]}
    activation_fn: tanh
  env_kwargs: {scenario: Optim, overrides: {vref_profile: models/tracking/ideal_profile.npz}}
  callback:
    - callbacks.episode_stats.EpisodeStatsCallback
    - callbacks.kl_servo.KLServoCallback: {kl_target: 0.02, lr_factor_max: 1.0}
    - callbacks.evaluation.DeterministicEvalCallback: {eval_freq: 500000, n_episodes: 500, seed: 1000000}
