"""The one flight loop (hgg.evaluation.chunk) and the one episode summary (hgg.model.episode_summary)."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from hgg.evaluation import fly_episodes
from hgg.evaluation.chunk import run_chunk
from hgg.evaluation.seeds import episode_seed
from hgg.model.episode_summary import (
    MEASURES,
    episode_columns,
    summarise_columns,
    summarise_episodes,
)


class _Steady:
    """Holds a small constant bank rate: episodes end at different steps, no file needed."""

    name = "steady"

    def reset(self, num_envs: int) -> None:
        self.n = num_envs

    def act(self, obs, env, episode_start):
        return np.tile(np.array([[0.05, 0.0]], dtype=np.float32), (len(obs), 1))


def _info(miss, alt, speed, success, violation, closest=None, **viol):
    info = {"miss_m": miss, "alt_err_m": alt, "speed_err_mps": speed, "success": success,
            "violation": violation, "violations": dict(viol)}
    if closest is not None:
        info["miss_closest_m"] = closest
    return info


def test_summary_of_hand_made_episodes() -> None:
    infos = [
        _info(10.0, -300.0, 4.0, True, False, 1.0),
        _info(20.0, 100.0, -8.0, True, True, 3.0, load=True),
        _info(60.0, -200.0, 0.0, False, False, 2.0, heating=False),
    ]
    s = summarise_episodes(infos)
    # the keys and their order are stored beside every kept policy (policy.json)
    assert list(s) == [
        "episodes", "success_rate", "violation_rate", "miss_mean_m", "miss_std_m", "miss_max_m",
        "alt_err_mean_m", "alt_err_max_m", "speed_err_mean_mps", "speed_err_max_mps",
        "miss_closest_mean_m", "miss_closest_max_m",
        "violation_heating_rate", "violation_dyn_pressure_rate", "violation_load_rate"]
    assert s["episodes"] == 3.0
    assert s["success_rate"] == pytest.approx(2 / 3) and s["violation_rate"] == pytest.approx(1 / 3)
    assert s["miss_mean_m"] == 30.0 and s["miss_max_m"] == 60.0
    assert s["miss_std_m"] == pytest.approx(math.sqrt((400 + 100 + 900) / 3))  # population sd
    assert s["alt_err_mean_m"] == 200.0 and s["alt_err_max_m"] == 300.0  # magnitudes
    assert s["speed_err_mean_mps"] == 4.0 and s["speed_err_max_mps"] == 8.0
    assert s["miss_closest_mean_m"] == 2.0 and s["miss_closest_max_m"] == 3.0
    assert s["violation_load_rate"] == pytest.approx(1 / 3)
    assert s["violation_heating_rate"] == 0.0 == s["violation_dyn_pressure_rate"]
    del infos[1]["miss_closest_m"]  # closest approach only where every episode has it
    assert "miss_closest_mean_m" not in summarise_episodes(infos)


def test_summary_reads_episode_columns_and_frames() -> None:
    pd = pytest.importorskip("pandas")
    infos = [_info(5.0, -1.0, 2.0, True, False), _info(7.0, 3.0, -4.0, False, True, load=True)]
    cols = episode_columns(infos)
    assert cols["viol_load"].tolist() == [False, True] and cols["alt_err_m"].tolist() == [-1.0, 3.0]
    frame = pd.DataFrame(cols)
    assert summarise_columns(frame) == summarise_episodes(infos)
    # the measures say which columns are magnitudes; a Series keeps its index
    alt = next(m for m in MEASURES if m.key == "alt")
    from hgg.model.episode_summary import measure_values

    out = measure_values(alt, frame["alt_err_m"])
    assert isinstance(out, pd.Series) and out.tolist() == [1.0, 3.0]


def test_training_checks_and_evaluation_chunks_fly_the_same_episodes() -> None:
    """run_chunk (nominal restarts, episodes.csv rows) and fly_episodes (random restarts,
    infos) fly one loop: the same seeds give the same first episodes, value for value."""
    seed0 = episode_seed("Short", 0, 0)
    ended: list[int] = []
    rows = run_chunk(_Steady(), "Short", 0, 4, 0, on_episode=ended.append)
    infos = fly_episodes(_Steady(), 4, "Short", seed=seed0)
    assert sum(ended) == 4 and len(ended) > 1  # episodes ended at different steps
    assert [r["seed"] for r in rows] == list(range(seed0, seed0 + 4))
    assert len({r["episode_steps"] for r in rows}) > 1
    for row, info in zip(rows, infos, strict=True):
        assert "terminal_observation" not in info
        for key in ("miss_m", "miss_closest_m", "alt_err_m", "speed_err_mps", "flight_time_s",
                    "end_reason", "episode_return", "episode_steps", "peak_heating_w_m2"):
            assert row[key] == info[key], key
        assert row["viol_load"] == info["violations"]["load"]
    # one summary of both: episodes.csv rows as columns, infos as infos
    frame = {k: np.array([r[k] for r in rows]) for k in rows[0]}
    assert json.dumps(summarise_columns(frame)) == json.dumps(summarise_episodes(infos))


def test_each_first_episode_counts_once() -> None:
    """fly_episodes returns one info per env even though rows that end keep flying."""
    infos = fly_episodes(_Steady(), 3, "Short", seed=123)
    assert len(infos) == 3
    alone = fly_episodes(_Steady(), 1, "Short", seed=124)
    assert alone[0]["miss_m"] == infos[1]["miss_m"]  # env i is seeded seed + i
