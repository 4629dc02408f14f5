"""Numerical predictor-corrector (NPC) entry guidance, FNPEG-style (Lu, JGCD 2014).

The baseline an entry-guidance engineer would fly beside the meta-RL policy and the LQR:
every guidance cycle it predicts the rest of the glide with the nominal model (scaled by
filtered lift and drag ratios) and corrects a bank-angle profile so that the prediction ends
on the target. See ``docs/npc.md``.

* :mod:`hgg.baselines.npc.predictor`: the compiled predictor and corrector, batched over episodes.
* :mod:`hgg.baselines.npc.filters`: fading-memory lift and drag ratio filters.
* :mod:`hgg.baselines.npc.controller`: :class:`NPCController`, the Controller of ``hgg eval
  --controller npc``.
* :mod:`hgg.baselines.npc.config`: :class:`NPCConfig`, its settings.
* :mod:`hgg.baselines.npc.navigation`: the Kalman filters on the noisy observation.
* :mod:`hgg.baselines.npc.route`: the steering point that makes it follow a route.
"""

from __future__ import annotations

from hgg.baselines.npc.config import NPCConfig
from hgg.baselines.npc.controller import NPCController, NPCRefusedError, check_scenario

__all__ = ["NPCConfig", "NPCController", "NPCRefusedError", "check_scenario",
           "make_npc_controller"]


def make_npc_controller(variant: str | None = None) -> NPCController:
    """The NPC controller, ``hgg eval --controller npc [--model VARIANT]``.

    Args:
        variant: None or ``"filters"`` (default: with the lift/drag filters),
            ``"no-filters"`` (the ablation: the nominal model throughout),
            ``"no-nav-filter"`` (the ablation: the state rebuilt from each noisy
            observation as it comes, without the navigation filter).

    Raises:
        ValueError: an unknown variant.
    """
    if variant in (None, "", "filters"):
        return NPCController(NPCConfig())
    if variant == "no-filters":
        return NPCController(NPCConfig(filters=False))
    if variant == "no-nav-filter":
        return NPCController(NPCConfig(), nav_filter=False)
    raise ValueError(f"unknown NPC variant {variant!r}; valid: filters, no-filters, "
                     "no-nav-filter")
