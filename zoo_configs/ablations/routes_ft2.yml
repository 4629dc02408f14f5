# Route recipe, eighth try 'routes_ft2' (issue 22, docs/routes.md): routes_ft with the action
# noise reopened and the route recipe's own learning rate and length. routes_ft, started
# from the paper policy, kept Val-Range6750 at 100 % but hardly learnt the zones in 4M steps
# (Val-NFZ 1-5 %): the paper policy's action noise has converged to a log-std of about -3.2
# (a standard deviation of 0.04 of the rate limits), too little to find a way round a zone,
# and a third of the learning rate moved it slowly. Here the log-std starts at -1.0 (0.37,
# about the route policy's own; hgg.learn.warm_start.NOISE), with lin_1.5e-3 over 6M steps;
# the rest, the quarter of the envs on the paper recipe's draws included, is routes_ft's.
# Seeds 102-104, chosen by the route validation conditions only:
#   hgg train --config zoo_configs/ablations/routes_ft2.yml --seed N \
#       --init-from models/ppo_lstm_optim --runs-dir runs/routes_ft2
# Exponent numbers need a dot and a signed exponent (1.0e-3).
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 6000000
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
    log_std_init: -1.0
  env_kwargs:
    scenario: Train-Routes-8%
    overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 10.0, speed_sigma_mps: 100.0,
                vref_through_start: true, vref_decay_s: 200.0,
                target_within_reach: true}
  vec_env_wrapper:
  - hgg.envs.mix.ScenarioMix:
      mix:
      - scenario: Optim
        envs: 16
        overrides: {range_spread_m: [-1.0e+6, 1.0e+6], target_within_reach: false}
  callback:
  - callbacks.episode_stats.EpisodeStatsCallback
  - callbacks.truncated_bptt.TruncatedBPTTCallback: {max_length: 16}
  - callbacks.kl_servo.KLServoCallback: {kl_target: 0.02, lr_factor_max: 1.0}
  - callbacks.freeze_norm.FreezeNormalizationCallback: {after_steps: 500000}
  - callbacks.evaluation.DeterministicEvalCallback:
      eval_freq: 500000
      n_episodes: 500
      seed: 1000000
      validation: [Val-Lateral-6%, Val-NFZ, Val-Global, Val-Range6750]
      val_episodes: 300
      keep_checks: true
      speed_bar_mps: 44.0
      average: {decay: 0.95, after_steps: 1000000}
