"""The front page's scorecard (replication.book.front) on small claims tables."""

import csv

import pytest

from replication.book import front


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


def closing_tables(tmp_path):
    write(tmp_path / "claims.csv", [
        {"scenario": "size", "test": "restated", "claim": "mixtures lift", "ours": "3 of 25",
         "verdict": "not testable: positive controls failed (x: 0 of 5)"},
        {"scenario": "size", "test": "restated", "claim": "the line inverts", "ours": "0 of 5",
         "verdict": "not testable: positive controls failed (x: 0 of 5)"},
        {"scenario": "height", "test": "restated", "claim": "mixtures lift", "ours": "1 of 25",
         "verdict": "not testable: positive controls failed (y: 4 of 5)"}])
    write(tmp_path / "inamura" / "claims.csv", [
        {"scenario": "headline", "claim": "every known behaviour is recognised",
         "ours": "60 of 60", "verdict": "holds (10 of 10)"},
        {"scenario": "shared", "claim": "every known behaviour is recognised",
         "ours": "59 of 60", "verdict": "holds (9 of 10)"},
        {"scenario": "GA", "claim": "GA generation beats averaging in log P",
         "ours": "3 of 35 (needs 80 %)", "verdict": "does not hold (3 of 35)"}])
    return front.claim_rows(tmp_path)


def test_the_closing_lists_name_each_claim_once_with_every_case(tmp_path):
    rows = closing_tables(tmp_path)
    held = front.closing_list(rows, "holds")
    assert held == ("- **Inamura**, *every known behaviour is recognised* (chapter "
                    "{doc}`9 <09_inamura_recognition>`). headline: 60 of 60 (counted: 10 of 10); "
                    "shared: 59 of 60 (counted: 9 of 10).")
    assert front.closing_list(rows, "does not hold").count("\n") == 0
    assert "3 of 35 (needs 80 %)" in front.closing_list(rows, "does not hold")
    assert front.closing_list(rows, "partly") == ""


def test_untestable_claims_are_grouped_by_their_reason(tmp_path):
    items = front.closing_list(closing_tables(tmp_path), "not testable").split("\n")
    assert items == [
        "- **Huang 2013** (size, restated; chapter {doc}`8 <08_results>`): positive controls "
        "failed (x: 0 of 5). It stops 2 claim rows: *mixtures lift*; *the line inverts*.",
        "- **Huang 2013** (height, restated; chapter {doc}`8 <08_results>`): positive controls "
        "failed (y: 4 of 5). It stops 1 claim row: *mixtures lift*."]


def test_the_scorecard_keeps_only_the_verdicts_head(tmp_path):
    closing_tables(tmp_path)
    rows = front.scorecard_rows(tmp_path)
    assert [r["verdict"] for r in rows][:3] == ["not testable"] * 3
    assert "ours" not in rows[0]


def test_an_unknown_verdict_or_kind_is_named():
    assert front.verdict_kind("holds partly (2 of 3)") == "partly"
    with pytest.raises(ValueError, match="verdict 'maybe' is none of holds"):
        front.verdict_kind("maybe")
    with pytest.raises(ValueError, match="kind 'often' is none of"):
        front.closing_list([], "often")
