"""Classical guidance to compare the learned policy with.

:mod:`~hgg.baselines.lqr`: the paper's LQR tracker of an optimal reference (Sec. V.B).
:mod:`~hgg.baselines.npc`: a numerical predictor-corrector (FNPEG-style). Both implement
:class:`hgg.envs.controller.Controller`; neither imports training code.
"""
