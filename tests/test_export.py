"""``hgg export``: the ONNX graph and the NumPy forward pass fly the episodes torch flies.

The equivalence test flies torch with ONNX Runtime and NumPy shadowing it (fed the same
observations and episode starts at every step: their actions must agree to 1e-5), then flies
each export on its own through the same episodes (success identical; closest approach and
terminal miss within the rounding floor of the precision; see docs/deploy.md): 200 full
episodes per scenario, Optim and PV=10, in the default suite. The float64 export (``--dtype
float64``) is flown against torch in float64, actions to 1e-5 and every episode's terminal
and closest miss to the issue's 1 cm, or to the float64 floor where the policy's own last-bit
changes already move them further (round 34's policy and after, docs/deploy.md).

The floor of a precision is measured on the policy the test flies: how far the misses move
when each of torch's own actions is changed at random by up to as many ulps as the exports'
actions were measured to differ from torch's in the same test (in ulps of the action scale,
1.0, of that precision; at least one). The exports sum the same products in another order, so
their actions differ by a few such ulps (10-12 for round 39's policy), and no
implementation of the same arithmetic can be asked to agree more closely than that.
"""

from __future__ import annotations

import json
import shutil
import subprocess
import sys

import numpy as np
import pytest
import torch as th

from hgg.cli import main
from hgg.common.provenance import file_digest
from hgg.evaluation import fly_episodes
from hgg.evaluation.factory import ModelMismatchError, build_controller, check_controller
from hgg.learn.export.manifest import sha256
from hgg.learn.export.onnx_controller import ExportLoadError, OnnxController, load_export
from hgg.learn.export.write import export_for_flight
from hgg.learn.policy_io import SHIPPED_MODEL_DIR, load_policy

ACTION_TOL = 1e-5
"""Largest per-step action difference from torch (the issue's bound)."""
CLOSEST_TOL_M = 0.01
"""Closest-approach miss agreement [m]."""
FLOOR_FACTOR = 3.0
"""Miss agreement of an export: this many times the floor of its precision, how far the same
episodes' misses already move when each of torch's own actions is changed at random by as
many ulps as the exports' actions differ from it (measured in the test, :func:`_ulp_floor`),
where that exceeds the fixed bound. Until round 39 the floor moved the actions by one ulp of
their own value; measured ratios of the float32 exports' worst terminal miss to that floor were
0.8 for round 26's policy, 2.4 for round 29's, 1.4 for round 30's and 2.2 for round 34's
(docs/deploy.md)."""
MISS_TOL_M = 0.01
"""Terminal-miss agreement of the float64 export with torch in float64 [m] (the issue's),
where the float64 floor is below it."""


@pytest.fixture(scope="module")
def exported(tmp_path_factory):
    """The shipped policy, exported."""
    th.set_num_threads(1)
    out = tmp_path_factory.mktemp("export") / "optim"
    manifest = export_for_flight(SHIPPED_MODEL_DIR, out)
    return out, manifest


@pytest.fixture(scope="module")
def exported64(tmp_path_factory):
    """The shipped policy, exported in float64."""
    th.set_num_threads(1)
    out = tmp_path_factory.mktemp("export64") / "optim"
    manifest = export_for_flight(SHIPPED_MODEL_DIR, out, "float64")
    return out, manifest


class Shadow:
    """Torch flies; ONNX Runtime and NumPy see the same inputs; the worst difference is kept."""

    def __init__(self, torch_ctrl, others):
        self.ref, self.others = torch_ctrl, others
        self.observation, self.obs_dim = torch_ctrl.observation, torch_ctrl.obs_dim
        self.worst = {o.name: 0.0 for o in others}
        self.steps = 0

    def reset(self, n):
        for c in (self.ref, *self.others):
            c.reset(n)

    def act(self, obs, env, starts):
        ref = self.ref.act(obs, env, starts)
        for o in self.others:
            self.worst[o.name] = max(self.worst[o.name],
                                     float(np.abs(o.act(obs, env, starts) - ref).max()))
        self.steps += 1
        return ref


def _metrics(infos):
    return (np.array([i["miss_m"] for i in infos]), np.array([i["miss_closest_m"] for i in infos]),
            np.array([bool(i["success"]) for i in infos]))


def _scale_ulp(dtype):
    """One ulp of the action scale, 1.0, in ``dtype``."""
    return np.spacing(dtype(1.0))


class Jitter:
    """Torch's own actions, each moved at random by k ulps of the action scale (1.0) of
    ``dtype``, k an integer from -ulps to +ulps."""

    def __init__(self, ctrl, seed, dtype=np.float32, ulps=1):
        self.ctrl, self.rng, self.dtype, self.ulps = ctrl, np.random.default_rng(seed), dtype, ulps
        self.step = _scale_ulp(dtype)
        self.observation, self.obs_dim = ctrl.observation, ctrl.obs_dim

    def reset(self, n):
        self.ctrl.reset(n)

    def act(self, obs, env, starts):
        a = np.asarray(self.ctrl.act(obs, env, starts), dtype=self.dtype)
        k = self.rng.integers(-self.ulps, self.ulps + 1, a.shape)
        # back in dtype, as the controller's own actions are
        return (a + k * self.step).astype(self.dtype)


def _dtype(precision):
    return np.float64 if precision == "float64" else np.float32


def _ulps(action_diff, precision):
    """An action difference in ulps of the action scale of ``precision``, rounded up, >= 1."""
    return max(1, int(np.ceil(action_diff / float(_scale_ulp(_dtype(precision))))))


def _ulp_floor(scenario, n, precision="float32", draws=3, ulps=1):
    """The floor of ``precision`` [m]: the largest change of any episode's terminal miss and
    closest approach when torch's own actions move by up to ``ulps`` ulps (``draws`` random
    draws), no success changing."""
    dtype = _dtype(precision)

    def torch():
        return build_controller("policy", str(SHIPPED_MODEL_DIR),
                                precision=None if precision == "float32" else precision)

    miss, closest, success = _metrics(fly_episodes(torch(), n, scenario, seed=10_000_000))
    floor_miss = floor_closest = 0.0
    for draw in range(draws):
        m, c, s = _metrics(fly_episodes(Jitter(torch(), draw, dtype, ulps), n, scenario,
                                        seed=10_000_000))
        assert (s == success).all()
        floor_miss = max(floor_miss, float(np.abs(m - miss).max()))
        floor_closest = max(floor_closest, float(np.abs(c - closest).max()))
    return floor_miss, floor_closest


def _check_equivalence(folder, scenario, n, reference=None):
    """Fly ``n`` episodes with torch (``reference``, default the float32 policy) shadowed by
    both exports, then each export alone; returns the worst differences measured per export
    (``action``, ``miss_m``, ``closest_m``) after checking the actions and the successes."""
    exports = [load_export("onnx", folder / "policy.onnx"), load_export("numpy", folder)]
    shadow = Shadow(reference or load_policy(SHIPPED_MODEL_DIR), exports)
    miss, closest, success = _metrics(fly_episodes(shadow, n, scenario, seed=10_000_000))
    assert shadow.steps > 100  # full episodes were flown
    for name, worst in shadow.worst.items():
        assert worst <= ACTION_TOL, f"{name}: action differs from torch by {worst:.3g}"
    measured = {}
    for ctrl in exports:
        m, c, s = _metrics(fly_episodes(ctrl, n, scenario, seed=10_000_000))
        measured[ctrl.name] = {"action": shadow.worst[ctrl.name],
                               "miss_m": float(np.abs(m - miss).max()),
                               "closest_m": float(np.abs(c - closest).max())}
        assert (s == success).all(), ctrl.name
    return measured


def _check_against_floor(measured, scenario, n, precision, draws, miss_tol):
    """Each export's misses within ``FLOOR_FACTOR`` times the floor measured with its own
    action difference (or within the fixed bounds where those are larger)."""
    ulps = _ulps(max(m["action"] for m in measured.values()), precision)
    floor, floor_closest = _ulp_floor(scenario, n, precision, draws, ulps)
    print(f"\n{scenario} {precision}, exports' actions within {ulps} ulps of torch's, floor "
          f"{floor:.4f} m (closest approach {floor_closest:.4f} m); exports: {measured}")
    for name, m in measured.items():
        assert m["closest_m"] <= max(CLOSEST_TOL_M, FLOOR_FACTOR * floor_closest), name
        assert m["miss_m"] <= max(miss_tol, FLOOR_FACTOR * floor), name
    return floor


@pytest.mark.parametrize("scenario", ["Optim", "PV=10"])
def test_exports_fly_the_torch_episodes(exported, scenario):
    measured = _check_equivalence(exported[0], scenario, 200)
    floor = _check_against_floor(measured, scenario, 200, "float32", 3, 0.0)
    # centimetres to metres (round 39's policy: 0.8 m on Optim, 12 m on PV=10), well inside the
    # 1 km success radius; a floor near it would leave the check without power
    assert 0.0 < floor < 100.0


@pytest.mark.parametrize("scenario", ["Optim", "PV=10"])
def test_float64_exports_fly_the_float64_torch_episodes(exported64, scenario):
    """Every episode's misses agree to 1 cm, or to the float64 floor where that is larger."""
    torch64 = build_controller("policy", str(SHIPPED_MODEL_DIR), precision="float64")
    measured = _check_equivalence(exported64[0], scenario, 200, torch64)
    floor = _check_against_floor(measured, scenario, 200, "float64", 2, MISS_TOL_M)
    assert floor < 0.5  # in double precision rounding moves the miss by centimetres at most


def test_float64_export_is_double_throughout(exported64, exported):
    out, m = exported64
    assert m["dtype"] == "float64" and m["onnx"]["state_dtype"] == "float64"
    assert exported[1]["dtype"] == "float32" and exported[1]["onnx"]["state_dtype"] == "float32"
    assert m["self_check_max_abs_action_diff"] <= 1e-12
    with np.load(out / "policy.npz") as z64, np.load(exported[0] / "policy.npz") as z32:
        for k in z32.files:
            if k != "layout":
                assert z64[k].dtype == np.float64, k
                np.testing.assert_array_equal(z64[k], z32[k].astype(np.float64))  # exact cast
    ctrl = load_export("onnx", out, precision="float64")
    ctrl.reset(2)
    action = ctrl.act(np.ones((2, 9)), None, np.ones(2))
    assert action.dtype == np.float64 and ctrl._h.dtype == np.float64
    with pytest.raises(ExportLoadError, match="a float64 export, not float32"):
        load_export("numpy", out, precision="float32")


def test_float64_torch_reference_leaves_the_float32_policy_alone():
    ctrl = load_policy(SHIPPED_MODEL_DIR)
    assert ctrl.with_precision("float32") is ctrl
    twin = ctrl.with_precision("float64")
    assert next(ctrl.policy.parameters()).dtype == th.float32
    assert next(twin.policy.parameters()).dtype == th.float64
    obs = np.array(ctrl.obs_mean)[None].repeat(3, 0) * np.array([[1.0], [2.0], [0.5]])
    starts = np.ones(3)
    a32 = ctrl.act(obs, None, starts)
    a64 = twin.act(obs, None, starts)
    assert a32.dtype == np.float32 and a64.dtype == np.float64
    assert np.abs(a64 - a32).max() <= ACTION_TOL
    with pytest.raises(ValueError, match="unknown precision"):
        ctrl.with_precision("float16")
    with pytest.raises(ValueError, match="takes no precision"):
        build_controller("lqr", None, precision="float64")


def test_manifest_says_what_the_files_are(exported):
    out, m = exported
    for name in ("policy.onnx", "policy.npz"):
        assert m["files"][name]["sha256"] == sha256(out / name)
    assert json.loads((out / "manifest.json").read_text()) == m
    assert m["source"]["model_sha256"] == file_digest(SHIPPED_MODEL_DIR)
    assert m["onnx"]["opset"] == 17
    fields = m["observation"]["fields"]
    assert [f["name"] for f in fields] == ["v_err_east", "v_err_north", "v_err_up", "d", "V",
                                            "psi_err", "h_err", "alpha", "sigma"]
    assert all(f["unit"] for f in fields)
    assert [a["name"] for a in m["action"]["fields"]] == ["bank_rate", "aoa_rate"]
    assert m["action"]["fields"][0]["scale_deg_s"] == 10.0
    assert m["guidance_period_s"] == 5.0
    assert m["recurrent_state"]["initial"] == "zeros"
    assert m["recurrent_state"]["shape"] == [1, "N", 42]
    assert m["versions"]["onnxruntime"] and m["versions"]["numpy"]
    assert m["self_check_max_abs_action_diff"] <= ACTION_TOL


def test_rate_command_is_the_scaled_clipped_action(exported):
    out, m = exported
    ctrl = OnnxController(out / "policy.onnx")
    mean = np.array(m["observation"]["normaliser"]["mean"])
    obs = np.repeat(mean[None], 3, axis=0) * np.array([[1.0], [3.0], [-5.0]])
    h = np.zeros((1, 3, 42), np.float32)
    action, rate = ctrl.session.run(["action", "rate_cmd"], {"obs": obs, "h_in": h, "c_in": h})
    assert np.abs(action).max() <= 1.0
    scale = [a["scale_rad_s"] for a in m["action"]["fields"]]
    np.testing.assert_allclose(rate, action * np.float32(scale), rtol=1e-6)


def test_numpy_forward_imports_no_torch(exported):
    code = ("import sys; from hgg.evaluation.factory import build_controller; "
            f"c = build_controller('numpy', {str(exported[0])!r}); "
            "import numpy as np; c.reset(2); a = c.act(np.ones((2, 9)), None, np.ones(2)); "
            "assert a.shape == (2, 2); assert 'torch' not in sys.modules, 'torch imported'")
    subprocess.run([sys.executable, "-c", code], check=True)


def test_refuses_a_file_changed_after_export(exported, tmp_path):
    copy = tmp_path / "copy"
    shutil.copytree(exported[0], copy)
    data = bytearray((copy / "policy.onnx").read_bytes())
    data[-1] ^= 1
    (copy / "policy.onnx").write_bytes(bytes(data))
    with pytest.raises(ExportLoadError, match="sha256 .* does not match"):
        load_export("onnx", copy / "policy.onnx")
    assert main(["eval", "--controller", "onnx", "--model", str(copy / "policy.onnx"),
                 "--scenarios", "Optim", "--episodes", "2", "--out", str(tmp_path / "r")]) == 3


def test_refuses_a_graph_without_the_state_inputs(tmp_path):
    from onnx import TensorProto, helper, save

    x = helper.make_tensor_value_info("obs", TensorProto.DOUBLE, ["N", 9])
    y = helper.make_tensor_value_info("action", TensorProto.DOUBLE, ["N", 9])
    graph = helper.make_graph([helper.make_node("Identity", ["obs"], ["action"])], "g", [x], [y])
    save(helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)]),
         tmp_path / "policy.onnx")
    with pytest.raises(ExportLoadError, match="no input h_in, c_in"):
        load_export("onnx", tmp_path / "policy.onnx")


def test_refuses_a_wrong_observation_size(exported, tmp_path):
    with np.load(exported[0] / "policy.npz") as z:
        arrays = {k: z[k] for k in z.files}
    for k in ("obs_mean", "obs_std"):
        arrays[k] = np.concatenate([arrays[k], np.ones(3)])
    arrays["feat0.W"] = np.concatenate([arrays["feat0.W"], np.zeros((90, 3), np.float32)], 1)
    np.savez(tmp_path / "policy.npz", **arrays)  # no manifest: nothing vouches for 12 inputs
    ctrl = build_controller("numpy", str(tmp_path / "policy.npz"))
    with pytest.raises(ModelMismatchError, match="size 12, but the glide env produces 9"):
        check_controller(ctrl)


def test_cli_exports_the_wide_policy_and_evaluates_it(tmp_path, capsys):
    wide = SHIPPED_MODEL_DIR.parent / "ppo_lstm_wide"
    assert main(["export", "--model", str(wide), "--out", str(tmp_path / "wide")]) == 0
    assert "opset 17" in capsys.readouterr().out
    assert main(["eval", "--controller", "numpy", "--model", str(tmp_path / "wide"),
                 "--scenarios", "Optim", "--episodes", "4", "--no-progress",
                 "--out", str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "episodes.csv").is_file()
    assert main(["eval", "--controller", "onnx", "--model", str(tmp_path / "none.onnx"),
                 "--out", str(tmp_path / "r2")]) == 3


def test_exports_an_sb3_checkpoint_with_two_lstm_layers(tmp_path):
    """sb3-contrib's own MlpLstmPolicy (no features layer, 64-64 head), two stacked layers."""
    from sb3_contrib import RecurrentPPO
    from stable_baselines3.common.vec_env import VecNormalize

    from hgg.envs.vec import GlideVecEnv

    th.set_num_threads(1)
    env = VecNormalize(GlideVecEnv(4, seed=3), gamma=0.99)
    model = RecurrentPPO("MlpLstmPolicy", env, n_steps=16, batch_size=64, n_epochs=1, seed=0,
                         policy_kwargs={"lstm_hidden_size": 16, "n_lstm_layers": 2})
    model.learn(64)
    model.save(tmp_path / "model.zip")
    env.save(str(tmp_path / "model_vecnormalize.pkl"))
    m = export_for_flight(tmp_path / "model.zip", tmp_path / "out")
    assert m["recurrent_state"]["shape"] == [2, "N", 16]
    assert [d["kind"] for d in m["layers"]] == ["lstm", "lstm", "dense", "dense", "dense"]
    assert m["self_check_max_abs_action_diff"] <= ACTION_TOL


def test_bench_prints_the_latency_table():
    from hgg.experiments import bench

    result: dict = {}
    text = bench._deploy_part(result)
    assert [r["runtime"].split(" (")[0] for r in result["deploy"]] == [
        "torch", "ONNX Runtime", "NumPy", "ONNX Runtime float64", "NumPy float64"]
    assert all(r["p50_ms"] <= r["p99_ms"] <= r["max_ms"] and r["model_bytes"] > 0
               for r in result["deploy"])
    assert "Target p99 <= 0.1 ms" in text


def test_cli_exports_in_float64_and_evaluates_it(tmp_path, capsys):
    assert main(["export", "--dtype", "float64", "--out", str(tmp_path / "e64")]) == 0
    assert "opset 17, float64 network" in capsys.readouterr().out
    assert json.loads((tmp_path / "e64" / "manifest.json").read_text())["dtype"] == "float64"
    assert main(["eval", "--controller", "onnx", "--model", str(tmp_path / "e64"),
                 "--scenarios", "Optim", "--episodes", "4", "--no-progress",
                 "--out", str(tmp_path / "r")]) == 0
    assert (tmp_path / "r" / "episodes.csv").is_file()
