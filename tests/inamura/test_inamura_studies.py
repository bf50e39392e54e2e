from pathlib import Path
from types import SimpleNamespace

import numpy as np
import pytest

from replication.inamura import command, generation_study, loop_sweep
from replication.inamura import development_study as study
from robot.whole_body import WHOLE_BODY_JOINTS

ROOT = Path(__file__).resolve().parents[2]


def test_the_knee_limit_bounds_only_the_knees_in_radians():
    limit = study.knee_limit(40.0)
    knees = [WHOLE_BODY_JOINTS.index(f"{s}_knee") for s in "lr"]
    np.testing.assert_allclose(limit.lower[knees], np.deg2rad(-40.0))
    np.testing.assert_allclose(limit.upper[knees], np.deg2rad(4.0), atol=1e-3)  # the iCub's
    others = np.setdiff1d(np.arange(20), knees)
    assert np.all(np.isinf(limit.lower[others])) and np.all(np.isinf(limit.upper[others]))
    motion = np.zeros((3, 20))
    motion[:, knees[0]] = np.deg2rad([-10.0, -60.0, -95.0])
    assert study.max_knee_deg(motion) == pytest.approx(95.0)
    assert limit.within_fraction(motion) == pytest.approx(1 / 3)
    assert study.max_knee_deg(limit.apply(motion)) == pytest.approx(40.0)


class _Elements:
    """Stand-in for MotionElements: only means_ and tags_ are read by the area rule."""

    def __init__(self, points_deg, side="l"):
        means = np.zeros((len(points_deg), 20))
        means[:, list(study.LEG_COLUMNS[side])] = np.deg2rad(points_deg)
        self.means_ = means
        self.tags_ = [("step", k, 0) for k in range(len(points_deg))]


def test_areas_follow_the_stated_rule():
    # the human lifts the knee to 90 deg at a hip of 80 deg; the limit is 40 deg
    knee = np.linspace(0.0, -90.0, 19)
    reference = np.zeros((19, 20))
    columns = study.LEG_COLUMNS["l"]
    reference[:, columns[0]] = np.deg2rad(80.0)
    reference[:, columns[1]] = np.deg2rad(knee)
    elements = _Elements([[80, -85, 0],    # on the deep part of the human trajectory: A
                          [80, -41, 0],    # near the clipped trajectory: B
                          [82, -38, 3],    # also B
                          [80, -10, 0],    # reachable part: neither
                          [20, -60, 0]])   # far from both: neither
    in_a, in_b = study.areas(elements, reference, "l")
    assert in_a.tolist() == [0] and in_b.tolist() == [1, 2]


#: Each study's command line with its computation stubbed: (module, stubs, file written).
STUDIES = {
    "generation": (generation_study, {"load_split": lambda: ({}, {}), "learn": lambda train: None,
                                      "generation_rows": lambda learned, train: [{"seed": 0}],
                                      "ablation_rows": lambda learned, train: [{"seed": 0}]},
                   "generation.csv"),
    "development": (study, {"run": lambda: (SimpleNamespace(outcome="stubbed"), {}),
                            "loop_rows": lambda development: [{"loop": 1}]}, "development.csv"),
    "loop sweep": (loop_sweep, {"sweep": lambda: ([{"loop": 1}], [{"seed": 1}])},
                   "development_sweep.csv"),
}


def _stub(monkeypatch, module, stubs, computing):
    for name, stub in stubs.items():
        monkeypatch.setattr(module, name, stub if computing else
                            lambda *_, name=name: pytest.fail(f"{name} ran"))


@pytest.mark.parametrize("name", STUDIES)
def test_a_study_writes_its_file_under_out(name, tmp_path, monkeypatch, capsys):
    module, stubs, file = STUDIES[name]
    _stub(monkeypatch, module, stubs, computing=True)
    module.main(["--out", str(tmp_path / "out")])
    assert (tmp_path / "out" / file).read_text().splitlines()[1] in ("0", "1")
    assert f"wrote {tmp_path / 'out' / file}" in capsys.readouterr().out


@pytest.mark.parametrize("name", STUDIES)
def test_a_study_s_help_and_a_bad_out_stop_before_computing(name, tmp_path, monkeypatch, capsys):
    module, stubs, _ = STUDIES[name]
    _stub(monkeypatch, module, stubs, computing=False)
    with pytest.raises(SystemExit) as stop:
        module.main(["--help"])
    assert stop.value.code == 0 and "--out DIR" in capsys.readouterr().out
    a_file = tmp_path / "a_file"
    a_file.write_text("x")
    for out, cause in ((a_file, "is not a folder"), (a_file / "below", "cannot be created")):
        with pytest.raises(SystemExit) as stop:
            module.main(["--out", str(out)])
        error = capsys.readouterr().err
        assert stop.value.code == 2 and f"--out: results folder {out} " in error and cause in error


def test_the_studies_write_to_the_results_folder_by_default():
    expected = ROOT / "data" / "results" / "inamura"
    assert command.parse_out([], "prog", "") == command.RESULTS_DIR == expected
