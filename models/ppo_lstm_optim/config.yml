# hgg train run config (block used, from zoo_configs/ppo_lstm_optim.yml)
hgg/HypersonicGlide-v0:
  n_envs: 64
  n_timesteps: 6000000
  policy: hgg.learn.policies.FusedLstmPolicy
  normalize:
    norm_obs: true
    norm_reward: true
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
    features_extractor_kwargs:
      features_dim: 90
    share_features_extractor: false
    lstm_hidden_size: 42
    critic_hidden_size: 21
    net_arch:
      pi:
      - 20
      vf:
      - 5
    activation_fn: tanh
  env_kwargs:
    scenario: Optim
    overrides:
      miss_bonus: 10.0
      miss_sigma_m: 150.0
      speed_bonus: 10.0
      speed_sigma_mps: 100.0
      range_spread_m:
      - -1000000.0
      - 1000000.0
      vref_through_start: true
      vref_decay_s: 200.0
  vec_env_wrapper:
  - hgg.envs.mix.ScenarioMix:
      mix:
      - scenario: Optim
        envs: 16
        overrides:
          fail_prob: 1.0
          fail_bias:
          - -0.4
          - 0.0
          lift_var: 0.05
          drag_var: 0.05
          density_var: 0.05
          speed_init_mps:
          - 7430.0
          - 7520.0
  callback:
  - callbacks.episode_stats.EpisodeStatsCallback
  - callbacks.truncated_bptt.TruncatedBPTTCallback:
      max_length: 16
  - callbacks.kl_servo.KLServoCallback:
      kl_target: 0.02
      lr_factor_max: 1.0
  - callbacks.freeze_norm.FreezeNormalizationCallback:
      after_steps: 500000
  - callbacks.evaluation.DeterministicEvalCallback:
      eval_freq: 250000
      n_episodes: 500
      seed: 1000000
      validation:
      - Val-Range7000
      - Val-PV7
      - Val-Divert0.7-600
      - Val-Range6750
      - Val-Range6750-PV7
      val_episodes: 500
      speed_bar_mps: 44.0
      average:
        decay: 0.95
        after_steps: 1000000

# --- source file ---
# # The main recipe (make train, make study): RecurrentPPO (sb3-contrib) on the "Optim" scenario,
# # Table 5 network with an LSTM, truncated backpropagation through time (sequences of at most 16
# # guidance steps, each resumed from the recurrent state stored in the rollout;
# # callbacks/truncated_bptt.py), an entropy bonus of 0.01, observation and reward statistics
# # frozen after 500k env steps, graded terminal terms on a hit, initial ranges drawn from
# # 7000-9000 km, Eq. 18a's speed profile scaled to pass through the start and returning to the
# # paper's over the first minutes, a quarter of the envs drawing harsher episodes than any test
# # row and starting with up to 50 m/s to spare, 6M env steps; the checks fly an exponential
# # moving average of the policy's weights.
# #   hgg train --config zoo_configs/ppo_lstm_optim.yml --seed 24
# #   python -m rl_zoo3.train --algo ppo_lstm --env hgg/HypersonicGlide-v0 --gym-packages hgg \
# #       --conf-file zoo_configs/ppo_lstm_optim.yml
# # Its settings are those of zoo_configs/ablations/r39_surplus_harsh.yml (docs/rounds/round38.md),
# # chosen in round 39 over r34_harsh_mix (the main recipe until then, whose harsh quarter starts
# # as Table 1) by the Optim checks and hgg's validation conditions alone, on seeds 18-25: the
# # worst validation success was the higher (99.95 % against 99.90 %); eight fresh seeds (26-33)
# # confirmed it before the switch. Round 34 had chosen r34_harsh_mix over r30_vref_decay (without
# # the harsh quarter) the same way, and round 30 r30_vref_decay over r29_vref_start.
# # That file also logs three Table 6 rows while training (selecting nothing) and keeps every
# # check's policy; neither changes the training (tests/test_train.py).
# # The policy kept (best/) is the check ranked highest by callbacks.evaluation.selection_key:
# # the Optim bar first, then (round 7's speed tier) a mean terminal speed error within the
# # paper's 44 m/s, then the worst success over the check and the validation conditions.
# # The learning rate falls linearly from 1.5e-3 to 0 over n_timesteps (the zoo's lin_ schedule);
# # the KL servo (Sec. III) steers the clip range to its target and may only lower the rate
# # (lr_factor_max 1). Its target, 0.02, is for SB3's approx_kl after 10 epochs of 4 minibatches;
# # the paper's 0.001 (for its own update scheme) holds the clip range at its floor here.
# # Exponent numbers need a dot and a signed exponent (1.0e-3, 1.0e+6): YAML reads 1e-3 as text.
# hgg/HypersonicGlide-v0:
#   n_envs: 64
#   n_timesteps: 6000000
#   policy: hgg.learn.policies.FusedLstmPolicy
#   # Adaptive observation scaling (running mean/variance, saved with the model) as Sec. III;
#   # reward scaling as well.
#   normalize: {norm_obs: true, norm_reward: true}
#   # 64 envs x 256 steps = 16384 steps, about 60-80 episodes per rollout (paper: ~60).
#   n_steps: 256
#   batch_size: 4096
#   n_epochs: 10
#   learning_rate: lin_1.5e-3
#   clip_range: 0.2
#   gamma: 0.99
#   gae_lambda: 0.95
#   # Keeps the policy exploring; without it the action std falls to 0.02 and the Optim bar is
#   # reached on fewer seeds (docs/rounds/round1.md).
#   ent_coef: 0.01
#   vf_coef: 0.5
#   max_grad_norm: 0.5
#   # Table 5: policy 90 -> LSTM 42 -> 20, value 90 -> LSTM 21 -> 5, tanh.
#   policy_kwargs:
#     features_extractor_class: hgg.learn.policies.TanhMlpFeatures
#     features_extractor_kwargs: {features_dim: 90}
#     share_features_extractor: false
#     lstm_hidden_size: 42
#     critic_hidden_size: 21
#     net_arch: {pi: [20], vf: [5]}
#     activation_fn: tanh
#   # Beside Eq. 20's terminal bonus, two graded terms paid on a hit (hgg.model.params.Reward):
#   # 10 exp(-(miss / 150 m)^2) + 10 exp(-(dV / 100 m/s)^2). Eq. 20 pays the same for a 10 m and
#   # a 900 m miss and barely shapes the arrival speed; these terms do (docs/rounds/round3.md),
#   # and the speed term's width still pulls a run that settles at 90-120 m/s (round 27).
#   # The initial range is drawn per episode from 8000 km +- 1000 km (round 28): a policy that
#   # has only seen 8000 km loses its energy on shorter flights. Short (6500 km) and
#   # Val-Range6750 stay outside it. With the range drawn, Eq. 18a's profile is scaled per
#   # episode to start at the initial speed (Mission.vref_through_start, round 29): the paper's
#   # starts 109 m/s below it at 8000 km and 231 m/s at 6500 km, and on shorter flights asked
#   # for a slow-down in the first minutes that only a dive could give. The scaled start then
#   # returns to the paper's profile with a 200 s time constant (Mission.vref_decay_s, round
#   # 30), so that the rest of the flight has Eq. 18a's energy budget: round 29's failures kept
#   # too much energy and ended past the target. A policy carries both settings (policy.json),
#   # so evaluation flies every scenario with them.
#   env_kwargs:
#     scenario: Optim
#     overrides: {miss_bonus: 10.0, miss_sigma_m: 150.0, speed_bonus: 10.0, speed_sigma_mps: 100.0,
#                 range_spread_m: [-1.0e+6, 1.0e+6], vref_through_start: true,
#                 vref_decay_s: 200.0}
#   # The last 16 of the 64 envs draw harsher episodes than any test row (round 34): both
#   # actuators failed in every episode, to a gain of 0.6-1.0 (Optim: each with probability 0.5,
#   # 0.7-1.0), and lift, drag and density spread 5 % (Optim: 3 %). Round 31 found Short's and
#   # PV=10's few losses in 10,000 made of a weakened actuator or a lift-to-drag ratio a few per
#   # cent off; here such a flight is in every rollout, and the test rows lie inside what training
#   # saw. Those envs also start at 7430-7520 m/s, against Table 1's 7430-7470 (round 39): the
#   # losses that remained were such flights with energy to spare, which a start 50 m/s fast at
#   # 7000 km reproduces (docs/study/surplus_probe/). The wrapper (hgg.envs.mix.ScenarioMix) tells
#   # those envs their scenario, in hgg's batch and in the zoo's alike; checks, validation
#   # conditions and the rule are unchanged.
#   vec_env_wrapper:
#     - hgg.envs.mix.ScenarioMix:
#         mix:
#           - scenario: Optim
#             envs: 16
#             overrides: {fail_prob: 1.0, fail_bias: [-0.4, 0.0], lift_var: 0.05, drag_var: 0.05,
#                         density_var: 0.05, speed_init_mps: [7430.0, 7520.0]}
#   callback:
#     - callbacks.episode_stats.EpisodeStatsCallback
#     - callbacks.truncated_bptt.TruncatedBPTTCallback: {max_length: 16}
#     - callbacks.kl_servo.KLServoCallback: {kl_target: 0.02, lr_factor_max: 1.0}
#     # VecNormalize's running statistics stop after 500k steps: the network's inputs then stop
#     # narrowing onto the nominal flights, and off-nominal starts (shorter ranges) stay within
#     # what the policy learnt over (docs/rounds/round2.md, round3.md and round5.md).
#     - callbacks.freeze_norm.FreezeNormalizationCallback: {after_steps: 500000}
#     # Every 250k steps: 500 Optim episodes (seeds 1,000,000+) and 500 of each validation
#     # condition (seeds 5,000,000+; Val-Range6750 added in round 2, Val-Range6750-PV7 in round
#     # 26); never a Table 6 test row.
#     - callbacks.evaluation.DeterministicEvalCallback:
#         eval_freq: 250000
#         n_episodes: 500
#         seed: 1000000
#         validation: [Val-Range7000, Val-PV7, Val-Divert0.7-600, Val-Range6750,
#                      Val-Range6750-PV7]
#         val_episodes: 500
#         # among checks at the Optim bar, those within the paper's 44 m/s mean |V - V_targ|
#         # rank first (round 7; round 5's rule kept a 93 m/s check on one seed of five)
#         speed_bar_mps: 44.0
#         # what the checks fly, rank and export as best/: an exponential moving average of the
#         # policy's weights (callbacks.weight_average.PolicyAverage), one update per rollout
#         # from 1M steps on, 0.95 kept per update (a half-life of about 221k steps). Training is
#         # untouched; the average smooths the check-to-check noise of the iterates (round 17).
#         average: {decay: 0.95, after_steps: 1000000}
