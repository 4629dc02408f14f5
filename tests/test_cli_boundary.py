"""hgg.cli.main is the one error boundary: a command raises, main prints one line."""

from __future__ import annotations

import sys
import types

import pytest

from hgg import cli


@pytest.fixture
def command(monkeypatch):
    """Register a command ``fake`` whose run raises what the test puts in ``raises``."""
    mod = types.ModuleType("fake_hgg_command")
    mod.raises = None  # type: ignore[attr-defined]

    def run(args):
        raise mod.raises

    mod.add_arguments = lambda p: None  # type: ignore[attr-defined]
    mod.run = run  # type: ignore[attr-defined]
    monkeypatch.setitem(sys.modules, mod.__name__, mod)
    monkeypatch.setitem(cli.COMMANDS, "fake", (mod.__name__, "a stand-in"))
    return mod


def _err(capsys) -> list[str]:
    return capsys.readouterr().err.splitlines()


def test_partly_failed_work_is_one_line_with_its_status(command, capsys):
    command.raises = cli.CommandFailed("2 job(s) failed:\n  a; b", status=1)
    assert cli.main(["fake"]) == 1
    assert _err(capsys) == ["hgg fake: error: 2 job(s) failed: a; b"]
    command.raises = cli.CommandFailed("half of it", status=4)
    assert cli.main(["fake"]) == 4


def test_interrupt_says_what_the_command_says(command, capsys):
    command.raises = KeyboardInterrupt()
    assert cli.main(["fake"]) == 130
    assert _err(capsys) == ["hgg fake: interrupted; nothing was written for the unfinished work"]
    command.ON_INTERRUPT = "run it again to continue"
    assert cli.main(["fake"]) == 130
    assert _err(capsys) == ["hgg fake: interrupted; run it again to continue"]


def test_study_errors_come_from_main(tmp_path, capsys):
    """hgg study raises; it prints nothing of its own (one line, from main)."""
    assert cli.main(["study", "--config", str(tmp_path / "none.yml"), "--out",
                     str(tmp_path / "o")]) == 2
    err = _err(capsys)
    assert len(err) == 1 and err[0].startswith("hgg study: error: ") and "none.yml" in err[0]
    assert cli.main(["study", "--config", "x.yml", "--seeds", "5-3", "--out", "o"]) == 2
    assert _err(capsys) == ["hgg study: error: --seeds: '5-3' is not a seed or a range A-B"]
