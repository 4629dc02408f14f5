"""The LQR benchmark of the paper's Sec. V.B: an optimal reference and a tracker that flies it.

* :mod:`hgg.baselines.lqr.reference` solves the open-source replacement of the paper's GPOPS-II
  trajectory: a two-phase optimal glide transcribed by Hermite-Simpson collocation and solved
  by CasADi and IPOPT, cached under ``models/lqr/``.
* :mod:`hgg.baselines.lqr.tracker` linearises the nominal dynamics along that reference, integrates the
  Riccati equation backwards with the weights of Table 9 and flies u_ref + du every guidance
  period; :func:`make_lqr_controller` returns it as a :class:`~hgg.envs.controller.Controller`.
* :mod:`hgg.experiments.reference` is ``hgg reference``.
"""

from __future__ import annotations

from hgg.baselines.lqr.reference import MISSIONS, Reference, load_reference, solve_reference
from hgg.baselines.lqr.tracker import LQRController, make_lqr_controller

__all__ = [
    "MISSIONS",
    "Reference",
    "load_reference",
    "solve_reference",
    "LQRController",
    "make_lqr_controller",
]
