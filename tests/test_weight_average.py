"""The weight average the checks may fly: its arithmetic, its resume, and a run that uses it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import torch
from _configs import small_main_config
from stable_baselines3.common.callbacks import BaseCallback

from callbacks.evaluation import DeterministicEvalCallback
from callbacks.weight_average import PolicyAverage


def _set(net: torch.nn.Linear, value: float) -> None:
    with torch.no_grad():
        net.weight.fill_(value)
        net.bias.fill_(-value)


def _net(value: float) -> torch.nn.Linear:
    net = torch.nn.Linear(2, 1)
    _set(net, value)
    return net


def test_average_starts_late_then_follows_the_ema_by_hand() -> None:
    net, avg = _net(1.0), PolicyAverage(decay=0.75, after_steps=100)
    avg.update(net, 99)  # before the start: nothing
    assert not avg.active
    with avg.swapped_in(net) as used:
        assert used is False and float(net.weight.detach()[0, 0]) == 1.0
    avg.update(net, 100)  # starts at the weights of the time
    _set(net, 5.0)
    avg.update(net, 200)  # 0.75 * 1 + 0.25 * 5 = 2
    _set(net, 10.0)
    avg.update(net, 300)  # 0.75 * 2 + 0.25 * 10 = 4
    assert avg.updates == 3 and avg.timesteps == 300
    with avg.swapped_in(net) as used:
        assert used is True
        assert torch.equal(net.weight, torch.full((1, 2), 4.0))
        assert torch.equal(net.bias, torch.full((1,), -4.0))
    # the module's own weights come back, exactly
    assert torch.equal(net.weight, torch.full((1, 2), 10.0))


def test_weights_come_back_when_the_block_raises() -> None:
    net, avg = _net(2.0), PolicyAverage(decay=0.5, after_steps=0)
    avg.update(net, 0)
    _set(net, 3.0)
    with pytest.raises(RuntimeError), avg.swapped_in(net):
        raise RuntimeError("a check failed")
    assert float(net.weight.detach()[0, 1]) == 3.0


@pytest.mark.parametrize("kwargs, msg", [
    ({"decay": 1.0}, "decay must lie in"), ({"decay": 0.0}, "decay must lie in"),
    ({"after_steps": -1}, "after_steps must be >= 0"),
])
def test_bad_settings_are_refused(kwargs: dict, msg: str) -> None:
    with pytest.raises(ValueError, match=msg):
        PolicyAverage(**kwargs)


def test_callback_refuses_a_malformed_average() -> None:
    with pytest.raises(ValueError, match="keys decay and after_steps"):
        DeterministicEvalCallback(average={"decay": 0.9, "start": 5})
    with pytest.raises(ValueError, match="decay must lie in"):
        DeterministicEvalCallback(average={"decay": 2.0})


def test_restore_takes_up_only_the_same_history(tmp_path: Path) -> None:
    net, avg = _net(1.0), PolicyAverage(decay=0.5, after_steps=0)
    avg.update(net, 1000)
    _set(net, 3.0)
    avg.update(net, 1512)  # average 2.0
    f = tmp_path / "weight_average.pt"
    avg.save(f)
    # resumed at the checkpoint right after that rollout end (rollouts of 512 steps)
    back = PolicyAverage(decay=0.5, after_steps=0)
    assert "resumed (2 updates" in back.restore(f, timesteps=1512, rollout=512)
    with back.swapped_in(net):
        assert float(net.weight.detach()[0, 0]) == 2.0
    # a checkpoint older than the saved average (a hard kill): start afresh
    old = PolicyAverage(decay=0.5, after_steps=0)
    assert "starts afresh" in old.restore(f, timesteps=1000, rollout=512) and not old.active
    # much later, other settings, a corrupt file, no file: afresh, with the reason
    assert "starts afresh" in PolicyAverage(0.5, 0).restore(f, 4096, 512)
    assert "other settings" in PolicyAverage(0.9, 0).restore(f, 1512, 512)
    f.write_bytes(b"not a torch file")
    assert "unreadable" in PolicyAverage(0.5, 0).restore(f, 1512, 512)
    assert "no saved weight average" in PolicyAverage(0.5, 0).restore(tmp_path / "none.pt", 0, 512)


class _Iterates(BaseCallback):
    """Records the policy's own weights at each rollout's end."""

    def __init__(self) -> None:
        super().__init__()
        self.seen: dict[int, dict[str, torch.Tensor]] = {}

    def _on_step(self) -> bool:
        return True

    def _on_rollout_end(self) -> None:
        self.seen[int(self.model.num_timesteps)] = {
            k: v.detach().clone() for k, v in self.model.policy.state_dict().items()}


def _config(tmp_path: Path, average: dict | None) -> Path:
    ev = {"eval_freq": 1024, "n_episodes": 3, "seed": 1_000_000, "keep_checks": True,
          "verbose": 0}
    if average is not None:
        ev["average"] = average
    return small_main_config(tmp_path / "avg.yml",
                             [{"callbacks.evaluation.DeterministicEvalCallback": ev}],
                             learning_rate=1.0e-3)


def test_a_run_checks_the_average_and_trains_on_the_iterate(tmp_path: Path) -> None:
    from hgg.learn.train import train

    runs = {}
    for name, average in (("plain", None), ("avg", {"decay": 0.5, "after_steps": 1024})):
        d = tmp_path / name
        d.mkdir()
        probe = _Iterates()
        out = train(_config(d, average), seed=8, runs_dir=d, progress=False, extra_callbacks=[probe])
        runs[name] = (Path(out["run_dir"]), probe.seen)
    plain, _ = runs["plain"]
    run, seen = runs["avg"]
    # the average never touches training: the iterates end bit for bit as without it
    a = torch.load(plain / "final" / "policy.pt", weights_only=True)
    b = torch.load(run / "final" / "policy.pt", weights_only=True)
    assert all(torch.equal(a[k], b[k]) for k in a)
    checks = [json.loads(x) for x in (run / "evaluations.jsonl").read_text().splitlines()]
    assert [(c["timesteps"], c["weights"]) for c in checks] == [(1024, "average"), (2048, "average")]
    # the 2048 check flew 0.25 w(1024) + 0.25 w(1536) + 0.5 w(2048), the iterates at the
    # rollout ends, by hand
    flown = torch.load(run / "checks" / "step_2048" / "policy.pt", weights_only=True)
    for k, v in flown.items():
        want = 0.25 * seen[1024][k] + 0.25 * seen[1536][k] + 0.5 * seen[2048][k]
        assert torch.allclose(v, want, rtol=0, atol=1e-6), k
    assert any(not torch.equal(flown[k], b[k]) for k in flown)  # not the final iterate
    saved = torch.load(run / "weight_average.pt", weights_only=True)
    assert saved["updates"] == 3 and saved["timesteps"] == 2048
    assert all(torch.equal(saved["state"][k], flown[k]) for k in flown)
    # a resumed run takes the average up where it was: two more rollout ends, five updates
    train(None, resume=run, n_timesteps=3072, progress=False)
    saved = torch.load(run / "weight_average.pt", weights_only=True)
    assert saved["updates"] == 5 and saved["timesteps"] == 3072
