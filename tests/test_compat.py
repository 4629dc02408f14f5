"""Files written before the layer folders keep loading: old module paths, zips, configs.

Before the move, hgg's modules sat flat in ``hgg/`` (``hgg.policies``, ``hgg.params``, ...).
Saved files name them: SB3 zips pickle their policy class by module path, ``policy.json``
and ``config.yml`` beside a trained policy name the policy classes, and users' zoo configs
name callbacks and policies. :mod:`hgg.common.compat` answers the old paths.
"""

from __future__ import annotations

import base64
import importlib
import json
import pickle
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

import hgg
from hgg.common.compat import MOVED
from hgg.common.dotted import import_dotted as resolve

ROOT = Path(__file__).resolve().parent.parent


@pytest.mark.parametrize("old", sorted(MOVED))
def test_an_old_module_path_is_the_module_at_its_new_path(old):
    assert importlib.import_module(old) is importlib.import_module(MOVED[old])


def test_old_paths_load_no_second_copy_of_a_module():
    # A fresh interpreter, importing old submodule paths first: each file runs once, under
    # its new name, and the classes seen through both names are one and the same.
    code = (
        "import sys, hgg\n"
        "import hgg.npc.predictor, hgg.lqr.tracker, hgg.policies\n"
        "from hgg.policies import FusedLstmPolicy\n"
        "import hgg.learn.policies as new\n"
        "assert FusedLstmPolicy is new.FusedLstmPolicy\n"
        "mods = {id(m): m for m in list(sys.modules.values())}.values()  # aliases: one each\n"
        "files = [getattr(m, '__file__', None) for m in mods]\n"
        "files = [f for f in files if f and '/hgg/' in f]\n"
        "assert len(files) == len(set(files)), sorted(f for f in files if files.count(f) > 1)\n"
        "assert hgg.npc.predictor.__name__ == 'hgg.baselines.npc.predictor'\n"
    )
    subprocess.run([sys.executable, "-c", code], check=True, cwd=ROOT)


def test_a_shipped_policy_that_names_old_paths_loads():
    # models/ppo_lstm_wide was written before the move (the default policy, since round 29,
    # after it: it names the new path)
    meta = json.loads((ROOT / "models" / "ppo_lstm_wide" / "policy.json").read_text())
    assert meta["policy_class"] == "hgg.policies.FusedLstmPolicy"
    from hgg.learn.policies import FusedLstmPolicy

    controller = hgg.load_policy(ROOT / "models" / "ppo_lstm_wide")
    assert isinstance(controller.policy, FusedLstmPolicy)
    new = json.loads((ROOT / "models" / "ppo_lstm_optim" / "policy.json").read_text())
    assert new["policy_class"] == "hgg.learn.policies.FusedLstmPolicy"
    assert isinstance(hgg.load_policy().policy, FusedLstmPolicy)


def test_a_config_naming_old_paths_loads_to_the_same_classes(tmp_path):
    from hgg.learn.config import load_config
    from hgg.learn.policies import FusedLstmPolicy

    text = (ROOT / "zoo_configs" / "ppo_lstm_optim.yml").read_text()
    assert "hgg.learn.policies" in text
    old = tmp_path / "old.yml"
    old.write_text(text.replace("hgg.learn.policies", "hgg.policies")
                   .replace("hgg.model.params", "hgg.params"))
    new_cfg = load_config(ROOT / "zoo_configs" / "ppo_lstm_optim.yml")
    old_cfg = load_config(old)
    assert old_cfg.policy is FusedLstmPolicy
    old_kw, new_kw = dict(old_cfg.policy_kwargs), dict(new_cfg.policy_kwargs)
    # policy_kwargs stay plain data; the class named in them resolves to the same class
    old_fx, new_fx = old_kw.pop("features_extractor_class"), new_kw.pop("features_extractor_class")
    assert old_fx == "hgg.policies.TanhMlpFeatures"
    assert resolve(old_fx) is resolve(new_fx)
    assert old_kw == new_kw


def _zip_with_old_class_path(tmp_path: Path) -> Path:
    """An SB3 zip whose pickled policy class names ``hgg.policies`` (as before the move)."""
    from sb3_contrib import RecurrentPPO

    from hgg.envs import GlideVecEnv
    from hgg.learn.policies import FusedLstmPolicy

    env = GlideVecEnv(2, "Optim", seed=0)
    model = RecurrentPPO(FusedLstmPolicy, env, n_steps=8, batch_size=16, seed=0, device="cpu",
                         policy_kwargs={"lstm_hidden_size": 4,
                                        "net_arch": {"pi": [4], "vf": [4]}})
    path = tmp_path / "new.zip"
    model.save(path)
    with zipfile.ZipFile(path) as z:
        members = {n: z.read(n) for n in z.namelist()}
    data = json.loads(members["data"])
    # Protocol 0 writes a class reference as text: "c<module>\n<name>\n".
    old_ref = b"chgg.policies\nFusedLstmPolicy\np0\n."
    assert pickle.loads(old_ref) is FusedLstmPolicy
    data["policy_class"][":serialized:"] = base64.b64encode(old_ref).decode()
    members["data"] = json.dumps(data).encode()
    old = tmp_path / "old.zip"
    with zipfile.ZipFile(old, "w") as z:
        for name, blob in members.items():
            z.writestr(name, blob)
    return old


def test_an_sb3_zip_pickled_with_old_paths_loads(tmp_path):
    from sb3_contrib import RecurrentPPO

    from hgg.learn.policies import FusedLstmPolicy
    from hgg.learn.policy_io import load_policy

    old = _zip_with_old_class_path(tmp_path)
    model = RecurrentPPO.load(old, device="cpu")
    assert type(model.policy) is FusedLstmPolicy
    controller = load_policy(old)
    assert isinstance(controller.policy, FusedLstmPolicy)
