"""The book's front page: one scorecard of both papers' claims, and a picture of the scene.

The scorecard reads the claims tables that ``make reproduce`` writes
(``data/results/claims.csv`` for Huang 2013, ``data/results/inamura/claims.csv`` for
Inamura), which ``tests/huang/test_reproduce.py`` and the Inamura tests recompute and compare,
so the front page states what the chapters compute without recomputing it.
"""

from __future__ import annotations

import csv
from pathlib import Path

from replication.huang.controls import SCRIPTED_ABOVE
from replication.huang.learning_figures import keyframes
from replication.huang.scenarios import TRIAL_SETTINGS, get_scenario, scenario_scene
from replication.pipeline.output import RESULTS_DIR
from robot.estimate import estimate_grasp
from robot.icub import load_icub
from robot.render import key_times
from robot.scripted import scripted_grasp

#: The chapter that judges each Huang claim, and each Inamura claim by a word of its text.
HUANG_CHAPTER = "08_results"
INAMURA_CHAPTERS = (("recognised", "09_inamura_recognition"),
                    ("unknown", "09_inamura_recognition"),
                    ("nodes", "10_inamura_nodes"),
                    ("averaging in log P", "11_generation_ga"),
                    ("loop", "12_mimesis_loop"), ("area B", "12_mimesis_loop"))


def _read(path: Path) -> list[dict]:
    if not path.is_file():
        raise FileNotFoundError(f"{path} is missing: `make reproduce` writes it")
    with path.open(newline="", encoding="utf-8") as handle:
        return list(csv.DictReader(handle))


def inamura_chapter(claim: str) -> str:
    """The chapter that judges an Inamura claim; a ValueError naming an unknown claim."""
    for word, chapter in INAMURA_CHAPTERS:
        if word in claim:
            return chapter
    raise ValueError(f"no chapter judges the Inamura claim {claim!r}")


def short_verdict(verdict: str) -> str:
    """A verdict without its reasons: "not testable" for "not testable: ..."."""
    return verdict.split(":")[0]


def claim_rows(results=RESULTS_DIR) -> list[dict]:
    """Every claim of both papers: its case, our numbers (``ours``), the full verdict with
    its reasons, and the chapter that judges it."""
    rows = [{"paper": "Huang 2013", "case": f"{r['scenario']}, {r['test']}",
             "claim": r["claim"], "ours": r["ours"], "verdict": r["verdict"],
             "chapter": HUANG_CHAPTER} for r in _read(results / "claims.csv")]
    rows += [{"paper": "Inamura", "case": r["scenario"], "claim": r["claim"],
              "ours": r["ours"], "verdict": r["verdict"],
              "chapter": inamura_chapter(r["claim"])}
             for r in _read(results / "inamura" / "claims.csv")]
    return rows


def scorecard_rows(results=RESULTS_DIR) -> list[dict]:
    """Every claim of both papers with our verdict and the chapter that judges it."""
    return [{"paper": r["paper"], "case": r["case"], "claim": r["claim"],
             "verdict": short_verdict(r["verdict"]), "chapter": r["chapter"]}
            for r in claim_rows(results)]


def scene_picture(width=640, height=400):
    """The iCub holding a box up: the scripted grasp of a 16 cm box in the size scenario's
    scene, at the start of its final hold (an RGB array, ``(height, width, 3)``)."""
    scene = scenario_scene(get_scenario("size"))
    box, centre = scene.placement(0.16)
    body = load_icub()
    q, t = scripted_grasp(body, box.width, centre, above=SCRIPTED_ABOVE)
    at = key_times(estimate_grasp(body, q, t), t, TRIAL_SETTINGS)[-1:]
    return keyframes(q, t, box, centre, at, width=width, height=height, camera="front",
                     settings=TRIAL_SETTINGS, stand=scene.stand(centre))[0]


#: Each kind of verdict, by how it starts, as a verb (one claim, several).
VERBS = {"holds": ("holds", "hold"), "partly": ("holds partly", "hold partly"),
         "does not hold": ("does not hold", "do not hold"),
         "not testable": ("is not testable", "are not testable")}


def scorecard_text(rows) -> str:
    """The front page's summary of the scorecard: per paper, how many claim rows hold, do
    not, hold partly, or could not be tested."""
    sentences = []
    for paper in dict.fromkeys(r["paper"] for r in rows):
        verdicts = [r["verdict"] for r in rows if r["paper"] == paper]
        counts = {kind: sum(v.startswith(kind) for v in verdicts) for kind in VERBS}
        sentences.append(f"{paper}: of {len(verdicts)} claim rows, "
                         + ", ".join(f"{n} {VERBS[kind][n != 1]}"
                                     for kind, n in counts.items() if n) + ".")
    return " ".join(sentences)


def verdict_kind(verdict: str) -> str:
    """The kind of a verdict, one of :data:`VERBS`' keys ("holds partly" is "partly"); a
    ValueError naming a verdict of no known kind."""
    if verdict.startswith("holds partly"):
        return "partly"
    for kind in VERBS:
        if verdict.startswith(kind):
            return kind
    raise ValueError(f"verdict {verdict!r} is none of {', '.join(VERBS)}")


def _link(chapter: str) -> str:
    """A MyST link to a chapter by its number: {doc}`8 <08_results>`."""
    return f"{{doc}}`{chapter[:2].lstrip('0')} <{chapter}>`"


def _count(verdict: str) -> str:
    """The count a verdict carries, "6 of 9" for "does not hold (6 of 9)"; "" if none."""
    head = verdict.split(":")[0]
    return head[head.index("(") + 1:head.rindex(")")] if "(" in head else ""


def closing_list(rows, kind: str) -> str:
    """A Markdown list of the claims of one verdict ``kind``, each claim once per paper with
    every case it was judged in and our numbers there; for "not testable", one item per
    reason, naming the claims it stops. "" when no claim has that verdict."""
    if kind not in VERBS:
        raise ValueError(f"kind {kind!r} is none of {', '.join(VERBS)}")
    chosen = [r for r in rows if verdict_kind(r["verdict"]) == kind]
    items = []
    if kind == "not testable":
        reasons = {}
        for r in chosen:
            reasons.setdefault((r["paper"], r["verdict"].partition(":")[2].strip()), []).append(r)
        for (paper, reason), group in reasons.items():
            claims = "; ".join(dict.fromkeys(f"*{r['claim']}*" for r in group))
            cases = ", ".join(dict.fromkeys(r["case"] for r in group))
            items.append(f"- **{paper}** ({cases}; chapter {_link(group[0]['chapter'])}): "
                         f"{reason}. It stops {len(group)} claim "
                         f"row{'s' * (len(group) != 1)}: {claims}.")
        return "\n".join(items)
    claims = {}
    for r in chosen:
        claims.setdefault((r["paper"], r["claim"]), []).append(r)
    for (paper, claim), group in claims.items():
        cases = "; ".join(f"{r['case']}: {r['ours'] or 'no numbers'}"
                          + (f" (counted: {_count(r['verdict'])})"
                             if _count(r["verdict"]) else "") for r in group)
        items.append(f"- **{paper}**, *{claim}* (chapter {_link(group[0]['chapter'])}). "
                     f"{cases}.")
    return "\n".join(items)
