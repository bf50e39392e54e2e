"""Figures the reader can turn (replication.book.interactive): offline HTML, the slider, poses."""

import hashlib
import re
from types import SimpleNamespace

import numpy as np
import pytest

from mimesis import LeftToRightHMM, ProtoSymbolSpace
from replication.book import interactive
from robot.grasp import Box, Stand
from robot.icub import load_icub


@pytest.fixture(scope="module")
def space_and_models():
    rng = np.random.default_rng(0)
    models = {}
    for k, name in enumerate(("a", "b", "c", "d")):
        data = [np.cumsum(rng.normal(0.1 * k, 0.05, (40, 2)), axis=0) for _ in range(4)]
        models[name] = LeftToRightHMM(3).fit(data)
    space = ProtoSymbolSpace(n_components=3, random_state=0).fit(list(models.values()),
                                                                 list(models))
    return space, models


def test_the_figure_html_loads_plotly_once_from_static_and_no_network(space_and_models):
    space, models = space_and_models
    html = interactive.figure_html(interactive.proto_symbol_space_figure(space, {}, []), "s")
    assert html.count("<script src=") == 1
    assert html.startswith('<script src="../_static/plotly.min.js"></script>')
    assert 'id="plotly-s"' in html and "cdn" not in html.lower()
    assert not re.search(r'src="(https?:)?//', html)
    with pytest.raises(ValueError, match="figure name 'a b' must be letters"):
        interactive.figure_html(interactive.proto_symbol_space_figure(space, {}, []), "a b")


def test_the_slider_moves_located_points_along_the_anchors_segment(space_and_models):
    space, models = space_and_models
    c = np.array([0.0, 0.5, 1.0])
    located, embedded = interactive.mixture_path(space, models, ("a", "b"), c)
    np.testing.assert_allclose(located[0], space.points_["b"], atol=1e-9)
    np.testing.assert_allclose(located[2], space.points_["a"], atol=1e-9)
    np.testing.assert_allclose(located[1], (space.points_["a"] + space.points_["b"]) / 2)
    # embed places a pure model where its own distances put it: at (or near) its anchor
    assert np.linalg.norm(embedded[2] - space.points_["a"]) < 0.1 * np.linalg.norm(
        space.points_["a"] - space.points_["b"])
    fig = interactive.proto_symbol_space_figure(space, {"ab": (("a", "b"), located, embedded)}, c)
    steps = fig.layout.sliders[0].steps
    assert [s.label for s in steps] == ["0", "0.5", "1"]
    moved = steps[1].args
    index = moved[1][0]  # the located point's trace
    assert fig.data[index].name == "ab: locate at c (a)"
    np.testing.assert_allclose([moved[0][k][0][0] for k in "xyz"], located[1])


def test_mismatched_paths_and_unknown_symbols_are_named(space_and_models):
    space, models = space_and_models
    with pytest.raises(ValueError, match=r"proto symbols \['z'\] are not in the space"):
        interactive.mixture_path(space, models, ("a", "z"), [0.5])
    with pytest.raises(ValueError, match="ab: 1 located and 1 embedded points for 2"):
        interactive.proto_symbol_space_figure(
            space, {"ab": (("a", "b"), np.zeros((1, 3)), np.zeros((1, 3)))}, [0.0, 1.0])


def test_the_pose_shows_the_palms_between_the_box_faces():
    body = load_icub()
    box, centre = Box.of_width(0.16), np.array([-0.28, 0.0, 0.65])
    fig = interactive.pose_figure(body, np.zeros(len(body.joint_names)), box, centre,
                                  Stand(position=(-0.28, 0.0)))
    assert [t.name for t in fig.data] == ["iCub", "palms", "box", "stand"]
    mesh = fig.data[2]
    assert np.allclose(sorted({*mesh.y}), [-0.08, 0.08])  # the box's width, centred
    assert min(fig.data[3].z) == 0.0 and max(fig.data[3].z) == pytest.approx(0.65 - 0.05)
    assert len(fig.data[0].x) % 3 == 0  # segments separated by gaps


def test_the_vendored_plotly_js_is_the_pinned_gl3d_bundle_of_the_installed_plotly():
    from plotly.offline import get_plotlyjs_version

    data = interactive.PLOTLY_BUNDLE.read_bytes()
    assert hashlib.sha256(data).hexdigest() == interactive.PLOTLY_SHA256
    assert data.startswith(f"/**\n* plotly.js (gl3d - minified) v{interactive.PLOTLY_VERSION}\n"
                           .encode())
    # the version the pinned plotly Python package is built for: its figures' JSON is that
    # plotly.js's schema
    assert get_plotlyjs_version() == interactive.PLOTLY_VERSION
    licence = (interactive.PLOTLY_BUNDLE.parent / "plotly-gl3d.LICENSE").read_text()
    assert licence.startswith("MIT License")


def test_plotly_js_is_written_once_and_a_changed_bundle_is_refused(tmp_path):
    path = interactive.write_plotly_js(tmp_path / "_static")
    assert path.name == "plotly.min.js"
    assert path.read_bytes() == interactive.PLOTLY_BUNDLE.read_bytes()
    assert sorted(p.name for p in path.parent.iterdir()) == ["plotly.min.js"]
    changed = tmp_path / "changed.js"
    changed.write_bytes(interactive.PLOTLY_BUNDLE.read_bytes() + b"\n")
    with pytest.raises(ValueError, match=r"changed\.js has SHA-256 [0-9a-f]{64}, not the pinned"):
        interactive.write_plotly_js(tmp_path / "other", changed)
    assert not (tmp_path / "other").exists()


def test_the_grasp_pose_is_the_motions_posture_at_its_grasp_instant():
    from robot.estimate import estimate_grasp
    from robot.scripted import scripted_grasp

    body = load_icub()
    centre = np.array([-0.28, 0.0, 0.65])
    q, t = scripted_grasp(body, 0.16, centre)
    scene = SimpleNamespace(placement=lambda value: (Box.of_width(value), centre),
                            stand=lambda c: Stand(position=tuple(c[:2])))
    fig = interactive.grasp_pose_figure(scene, SimpleNamespace(trajectory=q, times=t), 0.16,
                                        body)
    k = int(np.searchsorted(t, estimate_grasp(body, q, t).grasp_time))
    expected = interactive.pose_figure(body, q[k], Box.of_width(0.16), centre)
    np.testing.assert_array_equal(fig.data[1].x, expected.data[1].x)  # the same palms
    assert fig.data[2].name == "box" and fig.data[3].name == "stand"


def test_the_element_cloud_marks_areas_a_and_b_as_the_study_counts_them():
    from replication.inamura import development_study as study

    columns = study.LEG_COLUMNS["l"]
    reference = np.zeros((19, 20))
    reference[:, columns[0]] = np.deg2rad(80.0)
    reference[:, columns[1]] = np.deg2rad(np.linspace(0.0, -90.0, 19))
    means = np.zeros((4, 20))
    means[:, list(columns)] = np.deg2rad([[80, -85, 0], [80, -41, 0], [82, -38, 3],
                                          [20, -60, 0]])
    elements = SimpleNamespace(means_=means, tags_=[(study.STEP, k, 0) for k in range(4)])
    fig = interactive.element_cloud_figure(
        {"no loop": (elements, "l", []), "after": (elements, "r", [reference] * 2)}, reference)
    names = [t.name for t in fig.data]
    assert names == ["human (mean)", "elements", "area A (1)", "area B (2)",
                     "self (accepted, 2)", "human (mean)", "elements", "area A (0)",
                     "area B (0)"]
    np.testing.assert_allclose(fig.data[2].y, [-85.0])  # A: the deep knee
    np.testing.assert_allclose(sorted(fig.data[3].y), [-41.0, -38.0])
    # the self motions: one line, broken (NaN) between the two motions
    assert len(fig.data[4].x) == 2 * (19 + 1) and np.isnan(fig.data[4].x[19])
    # the first panel shows first; the menu shows each panel's traces and names its leg
    assert [t.visible for t in fig.data] == [True] * 4 + [False] * 5
    first, second = fig.layout.updatemenus[0].buttons
    assert second.args[0]["visible"] == [False] * 4 + [True] * 5
    assert second.args[1]["scene.yaxis.title.text"] == "r knee (deg)"
    assert fig.layout.scene.yaxis.title.text == "l knee (deg)"
    with pytest.raises(ValueError, match="side must be one of"):
        interactive.element_cloud_figure({"x": (elements, "x", [])}, reference)
    with pytest.raises(ValueError, match="no panels"):
        interactive.element_cloud_figure({}, reference)


def test_the_labelled_space_draws_anchors_groups_and_paths():
    anchors = {"a": np.zeros(3), "b": np.ones(3)}
    fig = interactive.labelled_space_figure(
        anchors, {"a": '"grasp a"', "b": '"grasp b"'},
        groups={"training": (np.zeros((5, 3)), "circle")},
        paths={"session": np.array([[0, 0, 0], [0.5, 0, 0], [1, 1, 1]])})
    assert [t.name for t in fig.data] == ["proto symbols", "training", "session"]
    assert list(fig.data[0].text) == ['"grasp a"', '"grasp b"']
    assert len(fig.data[2].x) == 3 and fig.data[2].mode == "lines+markers"
    with pytest.raises(ValueError, match=r"anchors \['b'\] have no label"):
        interactive.labelled_space_figure(anchors, {"a": "a"})
