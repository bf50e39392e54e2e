"""The committed data/results/ tables are what `python -m replication reproduce` computes now."""

import filecmp

import pytest

from replication.__main__ import main
from replication.reproduce import RESULTS_DIR, reproduce


def test_committed_tables_regenerate(tmp_path):
    written = reproduce(tmp_path, renders=False, progress=False)
    tables = sorted(p.name for p in written if p.suffix == ".csv")
    assert tables == sorted(p.name for p in RESULTS_DIR.glob("*.csv"))
    for name in tables:
        assert filecmp.cmp(tmp_path / name, RESULTS_DIR / name, shallow=False), (
            f"data/results/{name} differs from a fresh run: rerun `make reproduce` and commit")


def test_command_line_names_its_commands(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--help"])
    assert stop.value.code == 0
    assert "reproduce" in capsys.readouterr().out
