# Route recipe, sixth try 'routes_mix' (issue 22, docs/routes.md): routes_reach with a quarter
# of its envs (16 of 64) drawing the main recipe's own training episodes (Optim with its
# +-1000 km range spread) instead of Train-Routes-8%. The shipped route policy (routes_reach
# seed 102) misses Table 7's rows by 4-5 points, nearly all by arriving more than 1 km high;
# in Train-Routes-8% the great circle of the paper's envelope (latitudes within +-30 deg,
# 7000-9000 km) is a small corner of the globe's draws, one kind of three. The mix pays that
# corner a fixed share of every rollout (hgg.envs.vec.draw_scenarios; all 64 envs stay one
# batch). Checks still fly Train-Routes-8% and the route validation conditions; same seeds as
# routes_reach (102-104), chosen by the route validation conditions only:
#   hgg train --config zoo_configs/ablations/routes_mix.yml --seed N --runs-dir runs/routes_mix
# Exponent numbers need a dot and a signed exponent (1.0e-3).
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 8000000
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
    scenario: Train-Routes-8%
    overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 10.0, speed_sigma_mps: 100.0,
                velocity_error_frame: track, rotation_inputs: true,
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
