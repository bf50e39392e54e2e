"""The claims' computations (replication.inamura.claims) on small synthetic cases whose
answers are known in advance, and the model parts they rest on: the shared codebook,
the emission-floor share and the GA's ablation switches."""

import itertools

import numpy as np
import pytest

from mimesis.discrete import LeftToRightDHMM, ProtoSymbol, fit_proto_symbols
from mimesis.elements import MotionElements
from mimesis.genetic import GeneticSettings, genetic_search, population_log_likelihood
from mimesis.recognition import recognize
from replication.inamura import claims
from replication.inamura.recognition import Fold
from robot.whole_body import KNOWN, UNKNOWN

INPUTS = KNOWN + (UNKNOWN,)


def made_fold(known_R=100.0, unknown_R=5.0, unknown_row=None, wrong=()):
    """A Fold whose known inputs are labelled as themselves (except ``wrong``)."""
    scores = np.full((7, 6), -1000.0)
    scores[np.arange(6), np.arange(6)] = -100.0
    scores[6] = [-900.0, -905, -910, -902, -908, -904] if unknown_row is None else unknown_row
    labels = tuple("walk" if b in wrong else b for b in KNOWN) + ("swing",)
    R = np.array([known_R] * 6 + [unknown_R])
    return Fold(1, INPUTS, KNOWN, scores, labels, R)


def test_verdict_counts_cases_and_applies_the_share():
    assert claims.verdict(3, 3) == "holds (3 of 3)"
    assert claims.verdict(2, 3) == "does not hold (2 of 3)"
    assert claims.verdict(4, 5, share=0.8) == "holds (4 of 5)"
    assert claims.verdict(3, 5, share=0.8) == "does not hold (3 of 5)"
    with pytest.raises(ValueError, match="at least one case"):
        claims.verdict(0, 0)


def test_recognition_claim_fails_when_one_known_input_is_mislabelled():
    assert claims.recognised([made_fold(), made_fold()]) == (2, 2, 12, 12)
    assert claims.recognised([made_fold(), made_fold(wrong=("kick",))]) == (1, 2, 11, 12)


def test_unknown_claim_needs_a_tenfold_margin_and_a_flat_row():
    assert claims.unknown_row(made_fold()) == pytest.approx((20.0, 10 / 904.833), rel=1e-4)
    assert claims.unknown_passes(made_fold())
    assert not claims.unknown_passes(made_fold(unknown_R=10.0))  # ratio exactly 10: not below
    assert not claims.unknown_passes(made_fold(unknown_R=50.0))
    steep = [-100.0, -900, -900, -900, -900, -900]  # a best column: not flat
    assert not claims.unknown_passes(made_fold(unknown_row=steep))
    assert claims.unknown_row(made_fold(unknown_R=0.0))[0] == np.inf


def _curve(drop_at, slope=-0.001, low=0.5, high=1.0, seeds=3):
    return [{"nodes": n, "seed": s,
             "e_theta": (high if n < drop_at else low) + slope * n + 1e-4 * s}
            for n in range(10, 41) for s in range(seeds)]


def test_nodes_trend_finds_the_drop_and_the_rule_reads_it():
    rho, drop_at, mean = claims.nodes_trend(_curve(25))
    assert drop_at == 25 and rho < -0.7 and mean[10] > mean[40]
    assert claims.nodes_passes(rho, drop_at)
    rho, drop_at, _ = claims.nodes_trend(_curve(15))
    assert drop_at == 15 and not claims.nodes_passes(rho, drop_at)
    rising = [{**r, "e_theta": -r["e_theta"]} for r in _curve(25)]
    rho, drop_at, _ = claims.nodes_trend(rising)
    assert rho > 0.7 and not claims.nodes_passes(rho, drop_at)
    with pytest.raises(ValueError, match="at least 3 node counts"):
        claims.nodes_trend([r for r in _curve(25) if r["nodes"] < 12])


def test_ga_pairs_compare_the_same_behaviour_and_seed():
    rows = [{"behaviour": "swing", "method": m, "seed": str(s), "log_likelihood": str(v)}
            for m, values in (("ga", (-10, -10, -10, -10, -30)),
                              ("averaging", (-20, -20, -20, -20, -20)))
            for s, v in enumerate(values)]
    rows.append({"behaviour": "swing", "method": "dp", "seed": "", "log_likelihood": "0"})
    assert claims.ga_pairs(rows) == (4, 5)
    assert claims.verdict(*claims.ga_pairs(rows), share=claims.GA_SHARE) == "holds (4 of 5)"
    rows[0]["log_likelihood"] = "-25"
    assert claims.ga_pairs(rows) == (3, 5)


def _run(**changes):
    run = {"seed": "1000", "v_threshold": "2.0", "within_first": "0.3", "within_last": "0.8",
           "held_out_recognised": "14", "held_out": "14", "area_b_start_l": "0",
           "area_b_end_l": "3", "area_b_start_r": "2", "area_b_end_r": "4"}
    return {**run, **changes}


def test_loop_and_area_claims_per_run():
    assert claims.loop_passes(_run()) and claims.area_passes(_run())
    assert not claims.loop_passes(_run(within_last="0.3"))  # no gain
    assert not claims.loop_passes(_run(held_out_recognised="13"))
    assert not claims.area_passes(_run(area_b_end_r="2"))  # the right leg gains nothing


def test_claim_rows_say_not_testable_for_what_was_not_computed():
    nodes = [{"generator": "averaging", "data": "training", **r} for r in _curve(25)]
    rows = claims.claim_rows({"known": [made_fold()]}, nodes,
                             {name: None for name in claims.STUDY_FILES})
    assert [r["verdict"] for r in rows[:3]] == ["holds (1 of 1)"] * 3
    assert all(r["verdict"].startswith("not testable: ") for r in rows[3:])
    assert len(rows) == 2 + 1 + 1 + 2 and set(rows[0]) == {"scenario", "claim", "ours", "verdict"}
    runs = [_run(), _run(seed="1001", area_b_end_l="0")]
    rows = claims.claim_rows({"known": [made_fold()]}, nodes,
                             {"development_runs.csv": runs})
    assert [r["verdict"] for r in rows[-2:]] == ["holds (2 of 2)", "does not hold (1 of 2)"]


# --- the model parts the claims rest on -------------------------------------------------

def test_floor_share_is_the_floored_frames_part_of_the_viterbi_log_probability():
    floor = 1e-5
    dhmm = LeftToRightDHMM.from_parameters([[0.5, 0.5 - floor, floor]], [0.8],
                                           emission_floor=floor)
    labels = [0, 1, 2, 2, 0]
    total = (np.log(0.5) * 2 + np.log(0.5 - floor) + 2 * np.log(floor) + 4 * np.log(0.8)
             + np.log(0.2))
    assert dhmm.viterbi(labels)[0] == pytest.approx(total)
    assert dhmm.floor_share(labels) == pytest.approx(2 * np.log(floor) / total)
    assert dhmm.floor_share([0, 1, 0]) == 0.0


def _reversed_pair(n=6, T=40, seed=0):
    """Two 2-D behaviours along the same L-shaped path, one the other run backwards."""
    rng = np.random.default_rng(seed)
    s = np.linspace(0, 2, T)
    path = np.stack([np.minimum(s, 1), np.maximum(s - 1, 0)], axis=1)
    forward = [path + 0.02 * rng.standard_normal(path.shape) for _ in range(n)]
    backward = [path[::-1] + 0.02 * rng.standard_normal(path.shape) for _ in range(n)]
    return {"forward": forward, "backward": backward}


def test_shared_codebook_pools_the_behaviours_and_leaves_the_order_to_the_dhmms():
    data = _reversed_pair()
    train = {b: s[:5] for b, s in data.items()}
    own = MotionElements(n_states=4, n_mix=1).fit(train)
    shared = MotionElements(n_states=4, n_mix=1, shared=True).fit(train)
    assert shared.n_elements_ == own.n_elements_ == 8
    assert {t[0] for t in shared.tags_} == {"shared"} and list(shared.models_) == ["shared"]
    # shared, both behaviours are written with the same elements: only the order differs
    used = {b: set(shared.quantize(data[b][5]).tolist()) for b in data}
    assert len(used["forward"] & used["backward"]) >= 0.75 * len(used["forward"] | used["backward"])
    symbols = fit_proto_symbols(shared, train, n_states=4)
    for b in data:
        assert recognize(data[b][5], symbols).label == b


def test_shared_codebook_bad_use():
    data = _reversed_pair()
    shared = MotionElements(n_states=4, n_mix=1, shared=True).fit(data)
    with pytest.raises(ValueError, match="shared codebook has no per-behaviour CHMM"):
        shared.refit("forward", data["forward"])
    with pytest.raises(ValueError, match="shared must be True or False, got 'yes'"):
        MotionElements(n_states=4, n_mix=1, shared="yes").fit(data)


def test_exit_off_sums_every_last_state_by_brute_force():
    a = np.array([0.6, 0.7, 0.5])
    b = np.random.default_rng(1).dirichlet(np.ones(4), 3)
    labels = np.array([0, 3, 1, 2, 2, 0])
    total = -np.inf
    for steps in itertools.product((0, 1), repeat=len(labels) - 1):
        states = np.concatenate([[0], np.cumsum(steps)])
        if states[-1] > 2:
            continue
        term = np.log(b[states, labels]).sum() + sum(
            np.log(a[p] if q == p else 1 - a[p]) for p, q in zip(states[:-1], states[1:],
                                                                  strict=True))
        total = np.logaddexp(total, term)
    no_exit = population_log_likelihood(a, b, labels[None], exit=False)[0]
    assert no_exit == pytest.approx(total, rel=1e-12)
    assert population_log_likelihood(a, b, labels[None])[0] < no_exit


def test_a_uniform_initial_population_does_not_read_the_model():
    # only label 0 can be emitted: the model's initial population is the optimum at once,
    # a uniform one (20 genes over 5 labels) holds no chromosome of non-zero probability
    a, b = np.full(2, 0.5), np.tile([1.0, 0, 0, 0, 0], (2, 1))
    built = genetic_search(a, b, 20, GeneticSettings(n_generations=1), random_state=0)
    assert built.history[0] == pytest.approx(population_log_likelihood(a, b,
                                                                     np.zeros((1, 20), int))[0])
    plain = genetic_search(a, b, 20, GeneticSettings(n_generations=1, initial="uniform"),
                           random_state=0)
    assert plain.history[0] == -np.inf


def test_the_default_operators_are_the_model_informed_ones_bit_for_bit():
    rng = np.random.default_rng(3)
    a, b = rng.uniform(0.5, 0.9, 5), rng.dirichlet(np.full(12, 0.3), 5)
    default = genetic_search(a, b, 30, random_state=4)
    explicit = genetic_search(a, b, 30, GeneticSettings(initial="model", mutation="model",
                                                        exit=True), random_state=4)
    np.testing.assert_array_equal(default.labels, explicit.labels)
    np.testing.assert_array_equal(default.history, explicit.history)
    mutated = genetic_search(a, b, 30, GeneticSettings(mutation="uniform"), random_state=4)
    assert np.all(np.diff(mutated.history) >= 0)


@pytest.mark.parametrize(("field", "value", "message"), [
    ("initial", "random", r"initial must be one of \['model', 'uniform'\], got 'random'"),
    ("mutation", None, r"mutation must be one of \['model', 'uniform'\], got None"),
    ("exit", 1, "exit must be True or False, got 1")])
def test_bad_ablation_settings_are_named(field, value, message):
    with pytest.raises(ValueError, match=message):
        GeneticSettings(**{field: value})


def test_a_proto_symbols_floor_share_is_its_dhmms_on_the_quantised_motion():
    data = _reversed_pair()
    elements = MotionElements(n_states=4, n_mix=1).fit(data)
    proto = ProtoSymbol.fit(elements, data["forward"], 4)
    motion = data["backward"][0]
    assert proto.floor_share(motion) == proto.dhmm.floor_share(elements.quantize(motion))
    assert proto.floor_share(motion) > 0.5 > proto.floor_share(data["forward"][0])
