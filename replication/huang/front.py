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


def scorecard_rows(results=RESULTS_DIR) -> list[dict]:
    """Every claim of both papers with our verdict and the chapter that judges it."""
    rows = [{"paper": "Huang 2013", "case": f"{r['scenario']}, {r['test']}",
             "claim": r["claim"], "verdict": short_verdict(r["verdict"]),
             "chapter": HUANG_CHAPTER} for r in _read(results / "claims.csv")]
    rows += [{"paper": "Inamura", "case": r["scenario"], "claim": r["claim"],
              "verdict": short_verdict(r["verdict"]), "chapter": inamura_chapter(r["claim"])}
             for r in _read(results / "inamura" / "claims.csv")]
    return rows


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
