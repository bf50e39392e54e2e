"""The front page's scorecard (replication.huang.front) on small claims tables."""

import csv

import pytest

from replication.huang import front


def write(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    with path.open("w", newline="", encoding="utf-8") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]))
        writer.writeheader()
        writer.writerows(rows)


def test_the_scorecard_joins_both_papers_with_their_chapters(tmp_path):
    write(tmp_path / "claims.csv", [
        {"scenario": "size", "test": "restated", "claim": "every training mixture lifts a box",
         "ours": "3 of 25", "verdict": "not testable: positive controls failed (x: 0 of 5)"},
        {"scenario": "size", "test": "none (kinematics)", "claim": "the FK estimate moves",
         "ours": "monotone", "verdict": "holds (1 of 1)"}])
    write(tmp_path / "inamura" / "claims.csv", [
        {"scenario": "headline", "claim": "every known behaviour is recognised", "ours": "",
         "verdict": "holds (10 of 10)"},
        {"scenario": "GA", "claim": "GA generation beats averaging in log P", "ours": "",
         "verdict": "does not hold (3 of 35)"}])
    rows = front.scorecard_rows(tmp_path)
    assert [r["verdict"] for r in rows] == ["not testable", "holds (1 of 1)",
                                            "holds (10 of 10)", "does not hold (3 of 35)"]
    assert [r["chapter"] for r in rows] == ["08_results", "08_results",
                                            "09_inamura_recognition", "11_generation_ga"]
    assert front.scorecard_text(rows) == (
        "Huang 2013: of 2 claim rows, 1 holds, 1 is not testable. "
        "Inamura: of 2 claim rows, 1 holds, 1 does not hold.")
    assert front.scorecard_text(rows * 2).startswith(
        "Huang 2013: of 4 claim rows, 2 hold, 2 are not testable.")


def test_a_missing_claims_table_names_the_command(tmp_path):
    with pytest.raises(FileNotFoundError, match=r"claims.csv is missing: `make reproduce`"):
        front.scorecard_rows(tmp_path)


def test_an_inamura_claim_no_chapter_judges_is_named():
    with pytest.raises(ValueError, match="no chapter judges the Inamura claim 'robots dream'"):
        front.inamura_chapter("robots dream")
