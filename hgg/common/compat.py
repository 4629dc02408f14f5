"""Old module paths of hgg, kept importable after the move into layer folders.

Saved files name hgg's modules: an SB3 zip pickles its policy class by module path
(``hgg.policies.FusedLstmPolicy``), and zoo configs, ``config.yml`` files beside trained
policies and users' own scripts name callbacks, policies and reward settings the same way.
Those paths predate the layer folders (``hgg.learn.policies`` and so on). :func:`install`
puts a finder on :data:`sys.meta_path` that answers an old path with the module now at the
new one: the same module object, so a class unpickled by its old path *is* the class of the
new path, and ``isinstance`` checks keep holding. New code uses the new paths.
"""

from __future__ import annotations

import importlib
import importlib.abc
import importlib.machinery
import sys
from types import ModuleType

__all__ = ["MOVED", "install"]

#: old module path -> where that module lives now
MOVED: dict[str, str] = {
    "hgg.params": "hgg.model.params",
    "hgg.scenarios": "hgg.model.scenarios",
    "hgg.randomisation": "hgg.model.randomisation",
    "hgg.kernel": "hgg.model.kernel",
    "hgg.sim": "hgg.model.sim",
    "hgg.vref_profile": "hgg.model.vref_profile",
    "hgg.controllers": "hgg.envs.controller",
    "hgg.train": "hgg.learn.train",
    "hgg.config": "hgg.learn.config",
    "hgg.policies": "hgg.learn.policies",
    "hgg.buffers": "hgg.learn.buffers",
    "hgg.policy_io": "hgg.learn.policy_io",
    "hgg.tracking": "hgg.experiments.tracking",
    "hgg.lqr.cli": "hgg.experiments.reference",
    "hgg.lqr.reference": "hgg.baselines.lqr.reference",
    "hgg.lqr.tracker": "hgg.baselines.lqr.tracker",
    "hgg.lqr": "hgg.baselines.lqr",
    "hgg.npc.report": "hgg.experiments.npc_report",
    "hgg.npc.config": "hgg.baselines.npc.config",
    "hgg.npc.controller": "hgg.baselines.npc.controller",
    "hgg.npc.filters": "hgg.baselines.npc.filters",
    "hgg.npc.predictor": "hgg.baselines.npc.predictor",
    "hgg.npc": "hgg.baselines.npc",
    "hgg.evaluation.cli": "hgg.cli.eval",
    "hgg.evaluation.controllers": "hgg.evaluation.factory",
    "hgg.evaluate_all": "hgg.experiments.eval_all",
    "hgg.evaluate_lqr": "hgg.experiments.eval_lqr",
    "hgg.study": "hgg.experiments.study",
    "hgg.sweep": "hgg.experiments.sweep",
    "hgg.demo": "hgg.experiments.demo",
    "hgg.bench_train": "hgg.experiments.bench_train",
    "hgg.bench_learner": "hgg.experiments.bench_learner",
    "hgg.bench": "hgg.experiments.bench",
    "hgg.tables": "hgg.results.tables",
    "hgg.figures": "hgg.results.figures",
    "hgg.paper": "hgg.results.paper",
    "hgg.stats": "hgg.results.stats",
    "hgg.errors": "hgg.common.errors",
    "hgg.interrupts": "hgg.common.interrupts",
    "hgg.dotted": "hgg.common.dotted",
    "hgg.repo": "hgg.common.repo",
    "hgg.shipped": "hgg.common.shipped",
    "hgg.checks": "hgg.cli.args",
    "hgg.evaluate": "hgg.evaluation",
}


class _Alias(importlib.abc.Loader):
    """Loads an old path by importing the new one and handing back that same module."""

    def __init__(self, new: str) -> None:
        self.new = new

    def create_module(self, spec: importlib.machinery.ModuleSpec) -> ModuleType:
        # A stand-in: the import system stamps the spec's name on what this returns, and the
        # real module must keep its own.
        return ModuleType(spec.name)

    def exec_module(self, module: ModuleType) -> None:
        # The import system hands out whatever sys.modules holds under the name afterwards.
        sys.modules[module.__name__] = importlib.import_module(self.new)


class _OldPaths(importlib.abc.MetaPathFinder):
    def find_spec(self, fullname: str, path: object = None,
                  target: object = None) -> importlib.machinery.ModuleSpec | None:
        new = MOVED.get(fullname)
        if new is None:
            return None
        # an old package path (hgg.lqr) must accept imports of its old submodules
        package = any(old.startswith(fullname + ".") for old in MOVED)
        return importlib.machinery.ModuleSpec(fullname, _Alias(new), is_package=package)


_FINDER = _OldPaths()


def install() -> None:
    """Put the finder first on :data:`sys.meta_path` (once).

    First, because an old package path is answered with the new package, whose ``__path__``
    would let the ordinary path finder load a second copy of ``hgg/baselines/npc/x.py``
    under the old name ``hgg.npc.x``.
    """
    if _FINDER not in sys.meta_path:
        sys.meta_path.insert(0, _FINDER)
