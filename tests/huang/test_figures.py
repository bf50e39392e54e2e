import matplotlib.pyplot as plt
import numpy as np
import pytest
from toy_models import A, B, toy

from mimesis import ProtoSymbolSpace, StateSelection, generate, interpolate
from replication.huang import figures


@pytest.fixture(autouse=True)
def _close_figures():
    yield
    plt.close("all")


def selection(mean, sem, candidates=(2, 4)):
    mean = np.asarray(mean, dtype=float)
    return StateSelection(np.asarray(candidates), np.zeros((len(mean), 5)), mean,
                          np.asarray(sem, dtype=float), candidates[0], candidates[0])


def scenes(*leans_deg):
    reps = [{"torso_pitch_rad": np.deg2rad(d), "duration_s": 4.0 + 0.1 * k, "lift_m": 0.1}
            for k, d in enumerate(leans_deg)]
    return {"primitives": {"small_box": {"box_size_m": [0.15, 0.2, 0.1],
                                         "stand_height_m": 0.84, "repetitions": reps}}}


def test_scene_rows_give_ranges_in_table_units():
    header, rows = figures.scene_rows(scenes(14, 16, 15))
    assert len(rows) == 1 and len(rows[0]) == len(header)
    assert rows[0] == ("small box", "15 x 20 x 10", 84, "10", "14-16", "4.0-4.2", 3)


def test_scene_rows_name_a_primitive_without_repetitions():
    with pytest.raises(ValueError, match="'small_box' has no repetitions"):
        figures.scene_rows(scenes())


def test_sampled_motions_average_is_what_generate_returns():
    samples, normalised, average = figures.sampled_motions(A, 12, random_state=3)
    np.testing.assert_array_equal(average, generate(A, 12, random_state=3))
    lengths = [len(s) for s in samples]
    assert len(samples) == 12 and normalised.shape == (12, round(np.mean(lengths)), 2)
    for s, n in zip(samples, normalised, strict=True):  # Eq. 12 maps ends onto ends
        np.testing.assert_allclose([n[0], n[-1]], [s[0], s[-1]])


def test_selection_curves_has_a_panel_per_view_and_a_curve_per_primitive():
    fig = figures.selection_curves({"p": selection([1, 2], [0.1, 0.1]),
                                    "q": selection([2, 3], [0.1, 0.1])}, marked=4)
    per_primitive, total = fig.axes
    assert len(per_primitive.containers) == 2 and len(total.containers) == 1
    np.testing.assert_allclose(total.containers[0].lines[0].get_ydata(), [3, 5])


def test_distance_heatmap_annotates_every_entry():
    d = np.array([[0.0, 2.5], [2.5, 0.0]])
    fig = figures.distance_heatmap(d, ["a_b", "c"])
    ax = fig.axes[0]
    assert len(fig.axes) == 2  # the matrix and its colour bar
    assert sorted(t.get_text() for t in ax.texts) == ["0.0", "0.0", "2.5", "2.5"]
    assert [t.get_text() for t in ax.get_yticklabels()] == ["a b", "c"]


def test_proto_symbol_space_draws_anchors_and_mixtures_in_3d():
    C = toy([[1, -1], [2, 0], [0, 2]])
    D = toy([[3, 3], [0, 0], [1, 1]])
    space = ProtoSymbolSpace(n_components=3, random_state=0).fit([A, B, C, D],
                                                                 ["a", "b", "c", "d"])
    located = np.array([space.locate([0.5, 0.5, 0, 0])])
    embedded = np.array([space.embed(interpolate([A, B], [0.5, 0.5]))])
    fig = figures.proto_symbol_space(space, {"ab": (located, embedded)})
    ax = fig.axes[0]
    assert ax.name == "3d" and len(ax.texts) == 4
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["ab: locate", "ab: embed"]
    flat = ProtoSymbolSpace(n_components=2, random_state=0).fit([A, B, C], ["a", "b", "c"])
    with pytest.raises(ValueError, match="need a 3-D space, got 2"):
        figures.proto_symbol_space(flat)


def test_interpolation_panels_show_one_stay_line_per_state_and_one_mean_line_per_c():
    fig = figures.interpolation_panels([A, B], ("a", "b"), (0.0, 0.5, 1.0), 1, "y")
    stays, means, ratio = fig.axes
    assert len(stays.lines) == A.n_states and len(means.lines) == 3
    np.testing.assert_allclose(stays.lines[0].get_ydata()[[0, -1]],
                               [B.durations_[0], A.durations_[0]])
    np.testing.assert_allclose(ratio.lines[0].get_ydata()[[0, 10, 20]], [1, 0.5, 1])


def test_samples_and_average_plots_samples_then_the_average_in_degrees():
    samples, normalised, average = figures.sampled_motions(A, 4, random_state=0)
    fig = figures.samples_and_average(samples, normalised, average, 0, "x", 30.0)
    raw, norm = fig.axes
    assert len(raw.lines) == 4 and len(norm.lines) == 5
    np.testing.assert_allclose(norm.lines[-1].get_ydata(), np.rad2deg(average[:, 0]))


def test_generated_against_demonstrations_has_a_row_per_joint_and_a_column_per_primitive():
    demos = {"a": A.sample(3, random_state=0), "b": B.sample(2, random_state=0)}
    generated = {"a": generate(A, 5, random_state=0), "b": generate(B, 5, random_state=0)}
    fig = figures.generated_against_demonstrations(demos, generated, [0, 1], ["x", "y"], 30.0)
    assert len(fig.axes) == 4
    assert [len(ax.lines) for ax in fig.axes] == [4, 3, 4, 3]  # row-major: joint x, then y
    assert fig.axes[0].get_title() == "a"


def test_length_spread_plots_one_box_per_coefficient_and_the_expected_line():
    lengths = np.array([[30, 36, 33], [60, 66, 63]])
    fig = figures.length_spread([0.0, 1.0], lengths, [33, 63], 30.0, "small_box")
    (ax,) = fig.axes
    np.testing.assert_allclose(ax.lines[-1].get_ydata(), [1.1, 2.1])
    assert ax.get_xlabel() == "$c$ (small box)"


def test_state_durations_draws_a_segment_per_state_and_the_mean_length():
    fig = figures.state_durations({"a": A, "b": B}, {"a": [10, 12], "b": [8, 9, 10]})
    ax = fig.axes[0]
    widths = [p.get_width() for p in ax.patches]
    np.testing.assert_allclose(widths, np.r_[A.durations_, B.durations_])
    means = [line.get_xdata()[0] for line in ax.lines if line.get_linestyle() == "-"]
    assert means == [11.0, 9.0]


def test_lift_profiles_draws_height_and_separation_with_grasp_dots():
    times = np.arange(5) / 30.0
    curve = (times, np.array([0.6, 0.5, 0.5, 0.55, 0.6]), np.array([0.3, 0.2, 0.1, 0.1, 0.1]), 2)
    fig = figures.lift_profiles({"recordings": [curve, curve], "paper": [curve]}, "title")
    height, separation = fig.axes
    # a curve and a dot per trajectory, in cm; the dot at the grasp instant
    assert len(height.lines) == 6 and len(separation.lines) == 6
    np.testing.assert_allclose(height.lines[0].get_ydata(), 100 * curve[1])
    np.testing.assert_allclose(separation.lines[1].get_ydata(), [10.0])
    assert [t.get_text() for t in height.get_legend().get_texts()] == ["recordings", "paper"]
    plt.close(fig)


def test_keyframes_two_to_a_row_each_target_in_order_with_its_outcome(monkeypatch):
    """Fig. 7 / 10 at two pictures a row: a target's four key instants fill two rows, the
    targets in increasing order, each picture the render asked for (at its size)."""
    from types import SimpleNamespace

    from replication.huang import learning_figures as lf

    asked = []

    def fake_keyframes(trajectory, times, box, centre, at_times, width, height, **kwargs):
        asked.append((box, width, height))
        return [np.full((height, width, 3), 10 * k + box, np.uint8) for k in range(4)]

    monkeypatch.setattr(lf, "keyframes", fake_keyframes)
    monkeypatch.setattr(lf, "key_times", lambda estimate, times, settings: [0, 1, 2, 3])
    motion = SimpleNamespace(seed=0, trajectory=None, times=None)
    testing = [SimpleNamespace(motion=motion, target=t, estimate=None,
                               trial=SimpleNamespace(reason=r))
               for t, r in ((0.2, "tilted"), (0.1, "lifted"), (0.3, "ignored"))]
    testing[2] = SimpleNamespace(**{**vars(testing[2]), "motion": SimpleNamespace(seed=1)})
    result = SimpleNamespace(
        seeds=[0, 1], testing=testing, scenario=SimpleNamespace(quantity="size"),
        scene=SimpleNamespace(placement=lambda v: (round(v * 10), None), stand=lambda c: None))
    fig = lf.keyframe_figure(result, width=64, height=48)
    assert asked == [(1, 64, 48), (2, 64, 48)]  # seed 0 only, smallest target first
    axes = np.array(fig.axes).reshape(4, 2)
    assert axes[0, 0].get_title(loc="left") == "box size 10.0 cm, seed 0: lifted; start"
    assert [ax.get_title() for ax in axes[:2].ravel()[1:]] == ["reach", "grasp", "hold"]
    assert axes[2, 0].get_title(loc="left").startswith("box size 20.0 cm, seed 0: tilted")
    shown = [ax.get_images()[0].get_array() for ax in axes.ravel()]
    assert [int(a[0, 0, 0]) for a in shown] == [1, 11, 21, 31, 2, 12, 22, 32]
    assert shown[0].shape == (48, 64, 3)
    with pytest.raises(ValueError, match="columns must be 1, 2 or 4"):
        lf.keyframe_figure(result, columns=3)
