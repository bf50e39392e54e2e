"""The Inamura experiments: Table 1 as printed, leave-one-out recognition, E_theta, results."""

import csv

import numpy as np
import pytest

from mimesis.discrete import ProtoSymbol, generate_by_averaging, generation_error, mean_motion
from replication.inamura import claims, nodes, recognition, results
from replication.inamura.__main__ import main
from replication.inamura.command import RESULTS_DIR
from replication.inamura.paper import paper_table1
from replication.inamura.results import fold_rows
from robot.whole_body import KNOWN, N_REPETITIONS, UNKNOWN, load_all


@pytest.fixture(scope="module")
def data():
    return load_all(KNOWN + (UNKNOWN,))


@pytest.fixture(scope="module")
def last_fold(data):
    return recognition.fold(data, N_REPETITIONS)


def _committed(name):
    with open(RESULTS_DIR / name, newline="") as f:
        return list(csv.DictReader(f))


def test_paper_table1_as_printed():
    table = paper_table1()
    assert table.inputs == KNOWN + (UNKNOWN,)
    assert table.log_likelihoods.shape == (7, 6)
    np.testing.assert_allclose(table.recomputed_R(), table.R, atol=1.0)
    # the diagonal is each known row's best
    assert (table.log_likelihoods[:6].argmax(axis=1) == np.arange(6)).all()


def test_the_headline_recognises_the_known_and_only_the_post_hoc_codebook_rejects_the_unknown(
        data, last_fold):
    known = [k for k, b in enumerate(last_fold.inputs) if b in KNOWN]
    assert last_fold.inputs == recognition.INPUTS
    assert [last_fold.labels[k] for k in known] == list(KNOWN)
    # elements from the known six only: the unknown is taken for a known behaviour
    assert not claims.unknown_passes(last_fold)
    # with the unknown's own elements (chosen after seeing the above) its row is flat
    post_hoc = recognition.fold(data, N_REPETITIONS, codebook="observed")
    assert claims.unknown_passes(post_hoc)
    assert post_hoc.R[-1] < recognition.threshold([post_hoc])


def test_table1_csv_is_what_the_pipeline_computes(last_fold):
    committed = _committed("table1.csv")
    fresh = fold_rows(last_fold, paper_table1())
    assert [r["input"] for r in committed] == [r["input"] for r in fresh]
    for old, new in zip(committed, fresh, strict=True):
        for key, value in new.items():
            assert old[key] == str(value), (new["input"], key)


@pytest.mark.parametrize(("model", "codebook"), [("continuous", "none"), ("discrete", "shared"),
                                               ("discrete", "observed")])
def test_other_variants_rows_of_the_folds_file_are_what_the_pipeline_computes(data, model,
                                                                            codebook):
    fresh = fold_rows(recognition.fold(data, N_REPETITIONS, model=model,
                                       codebook="known" if codebook == "none" else codebook))
    committed = [r for r in _committed("table1_folds.csv") if r["model"] == model
                 and r["codebook"] == codebook and r["holdout"] == str(N_REPETITIONS)]
    assert len(committed) == len(fresh) == 7
    for old, new in zip(committed, fresh, strict=True):
        for key, value in new.items():
            assert old[key] == str(value), (new["input"], key)


def test_floor_shares_and_claims_files_are_what_the_pipeline_computes(last_fold):
    fresh = fold_rows(last_fold, floor=True, model="discrete", codebook="known",
                      holdout=N_REPETITIONS)
    committed = [r for r in _committed("table1_floor.csv") if r["codebook"] == "known"
                 and r["holdout"] == str(N_REPETITIONS)]
    assert [{k: str(v) for k, v in r.items()} for r in fresh] == committed
    assert all(0.0 <= float(r[m]) <= 1.0 for r in committed for m in last_fold.proto_symbols)
    assert [{k: str(v) for k, v in r.items()} for r in claims.compute(RESULTS_DIR)] == \
        _committed("claims.csv")


def test_e_theta_zero_against_itself_positive_against_another(data):
    elements = nodes.swing_elements(data)
    motion = nodes.generated(elements, data["swing"], 25, seed=0)
    assert generation_error(motion, motion) == 0.0
    own = generation_error(mean_motion(data["swing"]), motion)
    other = generation_error(mean_motion(data["walk"]), motion)
    assert 0.0 < own < other
    # the committed Fig. 8 rows: the same computation
    committed = {(int(r["nodes"]), int(r["seed"])): float(r["e_theta"])
                 for r in _committed("nodes.csv")
                 if (r["generator"], r["data"]) == ("averaging", "training")}
    assert committed[(25, 0)] == pytest.approx(own, abs=1e-6)
    assert sorted({n for n, _ in committed}) == list(nodes.NODES)
    again = generate_by_averaging(ProtoSymbol.fit(elements, data["swing"], 25), 30, 0)
    np.testing.assert_array_equal(again, motion)


def test_bad_input(data):
    with pytest.raises(ValueError, match="holdout must be a repetition in 1..10, got 11"):
        recognition.split(data, 11)
    with pytest.raises(ValueError, match="codebook must be one of"):
        recognition.proto_symbols(data, codebook="everything")
    with pytest.raises(ValueError, match=r"model must be one of \['discrete', 'continuous'\], "
                                         "got 'neural'"):
        recognition.fold(data, 1, model="neural")
    # named before any fold is learnt
    with pytest.raises(ValueError, match="model must be one of .*got 'neural'"):
        recognition.leave_one_out.uncached(data, model="neural")
    with pytest.raises(ValueError, match="codebook must be one of .*got 'everything'"):
        recognition.leave_one_out.uncached(data, codebook="everything")


def test_a_fold_scored_with_its_cached_elements_is_the_fold(data, last_fold):
    train, _ = recognition.split(data, N_REPETITIONS)
    again = recognition.fold(data, N_REPETITIONS,
                             elements=recognition.motion_elements(train))
    np.testing.assert_array_equal(again.log_likelihoods, last_fold.log_likelihoods)
    assert again.labels == last_fold.labels


def test_the_texts_reading_crawling_unknown(data):
    train, test = recognition.split(data, N_REPETITIONS)
    _, symbols = recognition.proto_symbols(train, known=recognition.TEXT_KNOWN)  # crawl's
    # elements are in the codebook (the six of Table 1), as the post-hoc codebook's unknown
    fold = recognition.score_fold(symbols, test, N_REPETITIONS, inputs=KNOWN)
    assert list(fold.proto_symbols) == list(KNOWN[:5])
    assert list(fold.labels[:5]) == list(KNOWN[:5])
    assert fold.R[5] * 10 < fold.R[:5].min()  # crawling, now unknown, is far below


def test_held_out_acceptance_judges_each_fold_by_the_others_threshold():
    def made(holdout, labels, R):
        inputs = ("swing", "walk", UNKNOWN)
        return recognition.Fold(holdout, inputs, ("swing", "walk"), np.zeros((3, 2)),
                                tuple(labels), np.array(R, dtype=float))

    folds = [made(1, ("swing", "walk", "walk"), (100, 40, 30)),
             made(2, ("swing", "walk", "swing"), (200, 300, 60)),
             made(3, ("swing", "swing", "walk"), (90, 5, 10))]
    # in sample: half of 40 accepts every correct known input of every fold
    assert recognition.threshold(folds) == 20.0
    # fold 1 by 90 / 2 (walk's 40 now fails), folds 2 and 3 by 40 / 2; fold 3's walk is
    # mislabelled; the unknown's 60 in fold 2 passes
    assert recognition.held_out_acceptance(folds) == (4, 6, 2, 3)
    with pytest.raises(ValueError, match="at least 2 folds, got 1"):
        recognition.held_out_acceptance(folds[:1])


def test_command_line_writes_under_out_and_names_a_bad_out(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(results, "compute", lambda: {"table1.csv": [{"R": 1.0}]})
    monkeypatch.setattr(claims, "compute", lambda out_dir: [{"verdict": "holds (1 of 1)"}])
    main(["--out", str(tmp_path / "out")])
    assert (tmp_path / "out" / "table1.csv").read_text() == "R\n1.0\n"
    assert (tmp_path / "out" / "claims.csv").read_text() == "verdict\nholds (1 of 1)\n"
    assert capsys.readouterr().out == (f"{tmp_path / 'out' / 'table1.csv'}\n"
                                       f"{tmp_path / 'out' / 'claims.csv'}\n")
    monkeypatch.setattr(results, "compute",
                        lambda: pytest.fail("computed before checking --out"))
    monkeypatch.setattr(claims, "compute", lambda out_dir: pytest.fail("claims before --out"))
    with pytest.raises(SystemExit) as stop:
        main(["--help"])
    assert stop.value.code == 0 and "--out DIR" in capsys.readouterr().out
    for out, cause in (("/proc/x", "is not writable"), (tmp_path / "out" / "table1.csv",
                                                          "is not a folder")):
        with pytest.raises(SystemExit) as stop:
            main(["--out", str(out)])
        error = capsys.readouterr().err
        assert stop.value.code == 2 and f"--out: results folder {out} " in error and cause in error
