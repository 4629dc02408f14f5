# RecurrentPPO (sb3-contrib) on the "Optim" scenario, Table 5 network with an LSTM, trained on
# whole sequences (sb3-contrib's default). The main config, zoo_configs/ppo_lstm_optim.yml, is this
# file plus truncated BPTT, which reaches 99 % success in about half the wall time
# (docs/rounds/speed.md).
#   hgg train --config zoo_configs/ppo_lstm_optim_fullseq.yml --seed 0
# and with
#   python -m rl_zoo3.train --algo ppo_lstm --env hgg/HypersonicGlide-v0 --gym-packages hgg \
#       --conf-file zoo_configs/ppo_lstm_optim_fullseq.yml
# Every hgg-specific setting sits in a callback's or the policy's keyword arguments.
# The learning rate falls linearly from 1.5e-3 to 0 over n_timesteps (the zoo's lin_ schedule);
# the KL servo (Sec. III) steers the clip range to its target and may only lower the rate
# (lr_factor_max 1). Its target, 0.02, is for SB3's approx_kl after 10 epochs of 4 minibatches;
# the paper's 0.001 (for its own update scheme) holds the clip range at its floor here.
# The first shipped policy (models/README.md, "History") was trained with these settings (seed 1).
# Exponent numbers need a dot and a signed exponent (1.0e-3, 1.0e+6): YAML reads 1e-3 as text.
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
  env_kwargs: {scenario: Optim}
  callback:
    - callbacks.episode_stats.EpisodeStatsCallback
    - callbacks.kl_servo.KLServoCallback: {kl_target: 0.02, lr_factor_max: 1.0}
    - callbacks.evaluation.DeterministicEvalCallback: {eval_freq: 500000, n_episodes: 500, seed: 1000000}
