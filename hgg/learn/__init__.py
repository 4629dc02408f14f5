"""Learning: training runs, their configs, the recurrent policies and saved policy files.

:mod:`~hgg.learn.train` runs RecurrentPPO from a zoo-style YAML (:mod:`~hgg.learn.config`);
:mod:`~hgg.learn.policies` and :mod:`~hgg.learn.buffers` are the policy and rollout buffer it
trains; :mod:`~hgg.learn.policy_io` saves and loads trained policies as controllers.
"""
