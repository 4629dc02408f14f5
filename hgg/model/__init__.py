"""The model of a glide flight: parameters, scenarios, randomisation and the compiled kernel.

Everything an episode is made of, above the pure physics of :mod:`hgg.core` and below the
Gymnasium envs: frozen parameter sets (:mod:`~hgg.model.params`, with the vehicle and mission
in ``params_flight``, simulation, reward and randomisation in ``params_episode``, and their
checks in ``params_checks``), the named test scenarios
of Table 6 (:mod:`~hgg.model.scenarios`), per-episode sampling (:mod:`~hgg.model.randomisation`),
the one compiled kernel that advances N episodes (:mod:`~hgg.model.kernel`, its array layout
in :mod:`~hgg.model.kernel_layout`), the metrics of an ended episode
(:mod:`~hgg.model.episode_summary`), the array state
around it (:mod:`~hgg.model.sim`) and reference speed profiles (:mod:`~hgg.model.vref_profile`).
"""
