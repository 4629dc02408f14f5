# Route recipe, seventh try 'routes_ft' (issue 22, docs/routes.md): the route policy learnt on
# top of the paper policy. Every route recipe so far starts from random weights and misses
# Table 7's rows by 2-5 points (arriving a few hundred metres high), while the paper policy
# holds them at 99.95-100 %. This one starts from the shipped paper policy
# (models/ppo_lstm_optim, round 30's seed 17: its weights and observation statistics, the
# statistics held fixed; hgg.learn.warm_start) and so observes what it does (the ENU frame,
# no rotation inputs). It trains on Train-Routes-8% with the filter, and a quarter of the envs
# keep flying the paper recipe's own draws (Optim, 7000-9000 km) so that what the policy
# knows is rehearsed as it learns the routes (hgg.envs.vec.draw_scenarios). A third of the
# learning rate and half the steps of routes_reach, since the start is a trained policy.
# Checks fly Train-Routes-8% and the route validation conditions, never a test row; seeds
# 102-104 as the route recipes before it, chosen by the route validation conditions only:
#   hgg train --config zoo_configs/ablations/routes_ft.yml --seed N \
#       --init-from models/ppo_lstm_optim --runs-dir runs/routes_ft
# Exponent numbers need a dot and a signed exponent (1.0e-3).
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 4000000
  policy: hgg.learn.policies.FusedLstmPolicy
  normalize: {norm_obs: true, norm_reward: true}
  n_steps: 256
  batch_size: 4096
  n_epochs: 10
  learning_rate: lin_5.0e-4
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
