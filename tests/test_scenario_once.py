"""One evaluation looks a scenario name up once: the command line (or the engine, for a
caller that passes names) resolves it, and the chunks, workers and seeds get the object."""

from __future__ import annotations

import pandas as pd
import pytest
from test_evaluate import PropController

from hgg.cli import args as checks
from hgg.common.errors import UsageError
from hgg.evaluation import engine
from hgg.model.params import Scenario
from hgg.model.scenarios import SCENARIOS


def test_the_engine_looks_each_name_up_once_and_flies_objects(monkeypatch):
    looked_up: list[str] = []
    flown: list[object] = []
    real_lookup, real_chunk = engine.get_scenario, engine.run_chunk

    def lookup(name, *a, **k):
        looked_up.append(name)
        return real_lookup(name, *a, **k)

    def chunk(controller, scenario, *a, **k):
        flown.append(scenario)
        return real_chunk(controller, scenario, *a, **k)

    monkeypatch.setattr(engine, "get_scenario", lookup)
    monkeypatch.setattr(engine, "run_chunk", chunk)
    by_name = engine.evaluate(PropController(), ["Optim", "Short"], 3, progress=False,
                              chunk_size=1)
    assert looked_up == ["Optim", "Short"]  # not once per chunk
    assert len(flown) == 6 and all(isinstance(s, Scenario) for s in flown)
    # objects are not looked up again, and fly the same episodes as their names
    looked_up.clear()
    by_object = engine.evaluate(PropController(), [SCENARIOS["Optim"], SCENARIOS["Short"]], 3,
                                progress=False, chunk_size=1)
    assert looked_up == []
    pd.testing.assert_frame_equal(by_name, by_object)


def test_the_command_line_passes_scenario_objects():
    named = checks.scenario_list("--scenarios", "Optim, PV=10")
    assert named == [SCENARIOS["Optim"], SCENARIOS["PV=10"]]
    assert checks.scenarios_with(named, {}) == named
    lagged = checks.scenarios_with(named, {"lag_s": 2.0})
    assert [s.name for s in lagged] == ["Optim", "PV=10"]  # the names keep their seeds
    assert all(s.actuator.lag_s == 2.0 for s in lagged)
    with pytest.raises(UsageError, match="--scenarios: unknown scenario 'Nope'; valid: Ideal, "):
        checks.scenario_list("--scenarios", "Optim,Nope")
    with pytest.raises(UsageError, match="--scenarios names Optim twice"):
        checks.scenario_list("--scenarios", "Optim,Optim")
    with pytest.raises(UsageError, match="names no scenario"):
        checks.scenario_list("--scenarios", " , ")
    assert checks.scenario_names("--scenarios", "Short,Optim") == ["Short", "Optim"]
