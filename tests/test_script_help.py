"""Every command-line script in scripts/ answers ``--help`` with its usage and exits 0 before
doing any work (issue 5: scripts with ``--help``). ``smoke_installed.py`` is the wheel check's
program, not a command-line tool."""

import runpy
import sys
from pathlib import Path

import pytest

SCRIPTS = Path(__file__).resolve().parents[1] / "scripts"
CLI = sorted(p.stem for p in SCRIPTS.glob("*.py") if p.stem != "smoke_installed")


def test_the_list_covers_the_scripts():
    assert len(CLI) >= 12 and {"run_pipeline", "seed_eval", "train_rl", "compare"} <= set(CLI)


@pytest.mark.parametrize("script", CLI)
def test_help(script, monkeypatch, capsys, tmp_path):
    monkeypatch.chdir(tmp_path)  # nothing may be written: the folder stays empty
    monkeypatch.setattr(sys, "argv", [f"{script}.py", "--help"])
    if script == "train_rl":
        pytest.importorskip("stable_baselines3")
    with pytest.raises(SystemExit) as exc:
        runpy.run_path(str(SCRIPTS / f"{script}.py"), run_name="__main__")
    assert exc.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage:") and f"{script}.py" in out.splitlines()[0]
    assert list(tmp_path.iterdir()) == []
