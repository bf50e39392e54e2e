"""`python -m replication reproduce`: the committed data/results/ tables; results written whole."""

import filecmp
import os
import shlex
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from replication.__main__ import main
from replication.huang import reproduce as rp
from replication.huang.reproduce import reproduce
from replication.pipeline.output import RESULTS_DIR, check_out_dir, write_results
from replication.pipeline.parallel import use_scheduler

ROOT = Path(__file__).resolve().parents[2]


def test_committed_tables_regenerate(tmp_path):
    """Every CSV in data/results/ (Tables I-IV and companions, chapter 13's two files) and
    gate.txt."""
    from replication.beyond import instructions

    written = [*reproduce(tmp_path, renders=False, progress=False, ungated=True),
               *instructions.write_results(tmp_path)]
    tables = sorted(p.name for p in written if p.suffix in (".csv", ".txt"))
    assert tables == sorted(p.name for p in (*RESULTS_DIR.glob("*.csv"),
                                             *RESULTS_DIR.glob("*.txt")))
    for name in tables:
        assert filecmp.cmp(tmp_path / name, RESULTS_DIR / name, shallow=False), (
            f"data/results/{name} differs from a fresh run: rerun `make reproduce` and commit")


def test_command_line_names_its_commands(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["--help"])
    assert stop.value.code == 0
    assert "reproduce" in capsys.readouterr().out


def test_the_instruct_example_of_the_help_runs_as_given(capsys):
    """Its training runs come from the results cache; without --write it only prints."""
    with pytest.raises(SystemExit) as stop:
        main(["instruct", "--help"])
    assert stop.value.code == 0
    example = capsys.readouterr().out.rpartition("python -m replication ")[2]
    assert "--write" not in example and main(shlex.split(example)) == 0
    assert "toward high_box" in capsys.readouterr().out


@pytest.fixture
def previous(tmp_path):
    """A results folder holding a previous set; returns (folder, {name: bytes})."""
    out = tmp_path / "results"
    out.mkdir()
    files = {"table1.csv": b"a,b\n1,2\n", "fig6.png": bytes(range(256)) * 40,
             "README.md": b"not part of the set\n"}
    for name, content in files.items():
        (out / name).write_bytes(content)
    return out, files


def assert_unchanged(out, files):
    assert sorted(p.name for p in out.iterdir()) == sorted(files)
    for name, content in files.items():
        assert (out / name).read_bytes() == content, f"{name} changed"
    assert not [p for p in out.parent.iterdir() if p.name.startswith(".")], "staging left behind"


def test_out_is_checked_before_any_computing(tmp_path, monkeypatch, capsys):
    def computing(**_):
        raise AssertionError("computed before checking --out")

    monkeypatch.setattr(rp, "results_set", computing)
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    for out, cause in ((a_file, "is not a folder"), (a_file / "below", "cannot be created")):
        with pytest.raises(SystemExit) as stop:
            main(["reproduce", "--out", str(out)])
        assert stop.value.code == 2
        error = capsys.readouterr().err
        assert str(out) in error and cause in error
    assert not list(tmp_path.glob(".*")), "the check must leave nothing behind"


def test_bad_scheduler_stops_before_computing(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(rp, "results_set", lambda **_: pytest.fail("computed"))
    try:
        with pytest.raises(SystemExit) as stop:
            main(["reproduce", "--out", str(tmp_path), "--scheduler", "nowhere:8786"])
    finally:
        use_scheduler(None)
    assert stop.value.code == 2 and "nowhere:8786" in capsys.readouterr().err


def test_a_new_set_replaces_the_old_and_keeps_other_files(previous):
    out, files = previous
    written = write_results(out, {"table1.csv": lambda p: p.write_bytes(b"new\n"),
                                  "table2.csv": lambda p: p.write_bytes(b"two\n")})
    assert written == [out / "table1.csv", out / "table2.csv"]
    assert (out / "table1.csv").read_bytes() == b"new\n"
    assert (out / "table2.csv").read_bytes() == b"two\n"
    assert (out / "fig6.png").read_bytes() == files["fig6.png"]
    assert (out / "README.md").read_bytes() == files["README.md"]


def test_a_failing_writer_leaves_the_previous_set(previous):
    out, files = previous

    def fails(path):
        path.write_bytes(b"half")
        raise OSError(28, "No space left on device")

    with pytest.raises(OSError, match="No space"):
        write_results(out, {"table1.csv": lambda p: p.write_bytes(b"new\n"), "fig6.png": fails})
    assert_unchanged(out, files)


def reproduce_in_subprocess(out, set_up, writers):
    """``python -m replication reproduce --out OUT`` in a subprocess whose heavy computation
    is replaced by ``writers`` (source of a dict name -> writer); ``set_up`` (source) runs
    after the imports."""
    script = "\n".join([
        "import os, resource, signal",
        # Ctrl-C raises KeyboardInterrupt, and a hang-up ends the process, even when this
        # test run ignores them (nohup ignores SIGHUP, & SIGINT, for every child)
        "signal.signal(signal.SIGINT, signal.default_int_handler)",
        "signal.signal(signal.SIGHUP, signal.SIG_DFL)",
        "from replication.huang import reproduce",
        f"reproduce.results_set = lambda **_: {writers}",
        "from replication.__main__ import main",
        set_up,
        f"main(['reproduce', '--out', {str(out)!r}])",
    ])
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    return subprocess.run([sys.executable, "-c", script], env=env, capture_output=True,
                          text=True, timeout=120)


def test_a_full_disk_leaves_the_previous_set(previous):
    out, files = previous
    run = reproduce_in_subprocess(
        out,
        "resource.setrlimit(resource.RLIMIT_FSIZE, (4096, 4096)); "
        "signal.signal(signal.SIGXFSZ, signal.SIG_IGN)",
        '{"table1.csv": lambda p: p.write_bytes(b"new\\n"), '
        '"fig6.png": lambda p: p.write_bytes(bytes(10_000))}',
    )
    assert run.returncode != 0 and "File too large" in run.stderr, run.stderr
    assert_unchanged(out, files)


@pytest.mark.parametrize("how", [signal.SIGINT, signal.SIGKILL, signal.SIGTERM, signal.SIGHUP],
                         ids=lambda how: how.name)
def test_an_interrupted_run_leaves_the_previous_set(previous, how):
    out, files = previous
    run = reproduce_in_subprocess(
        out, "",
        '{"table1.csv": lambda p: p.write_bytes(b"new\\n"), '
        f'"fig6.png": lambda p: (p.write_bytes(b"half"), os.kill(os.getpid(), {int(how)}))}}',
    )
    assert run.returncode != 0
    if how != signal.SIGINT:  # no clean-up possible: the staging folder stays, hidden, ...
        assert list(out.parent.glob(".results.new-*"))
        check_out_dir(out)  # ... until the next run's check of the folder removes it
    assert_unchanged(out, files)


def test_an_interrupted_run_under_an_ignored_sigint_still_leaves_the_previous_set(previous):
    out, files = previous
    ignoring = signal.signal(signal.SIGINT, signal.SIG_IGN)  # as under nohup or `make test &`
    try:
        run = reproduce_in_subprocess(
            out, "", '{"table1.csv": lambda p: p.write_bytes(b"new\\n"), '
                     '"fig6.png": lambda p: os.kill(os.getpid(), signal.SIGINT)}')
    finally:
        signal.signal(signal.SIGINT, ignoring)
    assert run.returncode != 0 and "KeyboardInterrupt" in run.stderr
    assert_unchanged(out, files)


def test_instruct_refuses_a_start_that_is_not_finite_before_computing(monkeypatch, capsys):
    import replication.beyond.instructions as instructions
    monkeypatch.setattr(instructions, "instruct_once", lambda *a: pytest.fail("computed"))
    with pytest.raises(SystemExit) as stop:
        main(["instruct", "go higher", "--from", "nan", "0.5"])
    assert stop.value.code == 2
    assert ("error: --from needs two finite coefficients; got [nan, 0.5]"
            in capsys.readouterr().err)


@pytest.mark.parametrize("command, computing", [
    ("replication.instruct", "write_results"),
    ("replication.inamura.__main__", "write"),
    ("replication.inamura.generation_study", "load_split"),
    ("replication.inamura.development_study", "run"),
])
def test_every_command_checks_the_scheduler_before_computing(command, computing, tmp_path,
                                                             monkeypatch, capsys):
    import importlib

    from replication.pipeline import parallel

    module = importlib.import_module("replication.beyond.instructions" if command ==
                                     "replication.instruct" else command)
    monkeypatch.setattr(module, computing, lambda *a, **k: pytest.fail("computed"))
    monkeypatch.setattr(parallel, "CONNECT_TIMEOUT", 1)
    use_scheduler("tcp://127.0.0.1:9")  # as MIMESIS_SCHEDULER sets it: nothing listens there
    try:
        with pytest.raises(SystemExit) as stop:
            if command == "replication.instruct":
                main(["instruct", "--write", "--out", str(tmp_path)])
            else:
                module.main(["--out", str(tmp_path)])
    finally:
        use_scheduler(None)
    assert stop.value.code == 2
    error = capsys.readouterr().err
    assert "MIMESIS_SCHEDULER" in error and "tcp://127.0.0.1:9" in error, error


@pytest.mark.parametrize("argv, dataset, regenerate", [
    (["reproduce"], "robot.demonstrations", "python -m robot.demonstrator"),
    (["instruct", "--write"], "robot.demonstrations", "python -m robot.demonstrator"),
    ("replication.inamura.__main__", "robot.whole_body", "python -m robot.whole_body"),
])
def test_missing_data_are_named_with_their_command_before_computing(argv, dataset, regenerate,
                                                                    tmp_path, monkeypatch,
                                                                    capsys):
    import importlib

    import replication.beyond.instructions as instructions

    monkeypatch.setattr(importlib.import_module(dataset), "DATA_DIR", tmp_path / "moved")
    monkeypatch.setattr(rp, "results_set", lambda **_: pytest.fail("computed"))
    monkeypatch.setattr(instructions, "write_results", lambda *a: pytest.fail("computed"))
    with pytest.raises(SystemExit) as stop:
        if isinstance(argv, list):
            main([*argv, "--out", str(tmp_path / "out")])
        else:
            module = importlib.import_module(argv)
            monkeypatch.setattr(module, "write", lambda *a: pytest.fail("computed"))
            module.main(["--out", str(tmp_path / "out")])
    error = capsys.readouterr().err
    assert stop.value.code == 1 and str(tmp_path / "moved") in error, error
    assert f"regenerate it with `{regenerate}`" in error
