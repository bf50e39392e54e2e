"""Figures the reader can turn (plotly), for a book that builds and reads offline.

plotly's JavaScript is written once into the built book's ``_static`` by this module's
Sphinx extension (:func:`setup`, named in ``book/_config.yml``): no CDN, not once per
figure. It is plotly.js's ``gl3d`` partial bundle (the 3-D traces, 1.75 MB against the
full bundle's 4.8 MB), vendored in ``vendor/`` at the version the installed plotly is
built for and checked against its pinned SHA-256 (``vendor/README.md``).
:func:`figure_html` gives a figure's HTML with one ``<script>`` tag that loads it and a
fixed ``div`` id, so a notebook's stored output is the same on every run.

- :func:`proto_symbol_space_figure`: the anchors of a 3-D proto-symbol space and, with
  a slider over the mixing coefficient, where ``locate`` and ``embed`` put each
  scenario's mixture (:func:`mixture_path`).
- :func:`pose_figure`: a body's pose (its kinematic tree, palms) with the box and its
  stand; :func:`grasp_pose_figure`: the iCub's at a motion's grasp instant.
- :func:`labelled_space_figure`: chapter 13's labelled space with mixtures and instructed
  moves; :func:`element_cloud_figure`: chapter 12's motion elements of a leg, before and
  after the loop (a menu picks the panel).
"""

from __future__ import annotations

import hashlib
from pathlib import Path

import numpy as np
import plotly.graph_objects as go

from mimesis import interpolate
from robot.drawing import _skeleton
from robot.estimate import estimate_grasp
from robot.icub import load_icub

#: The file plotly's JavaScript is written to, in the built book's ``_static``.
PLOTLY_JS = "plotly.min.js"
#: The vendored plotly.js bundle (npm ``plotly.js-gl3d-dist-min``), its version and SHA-256.
PLOTLY_BUNDLE = Path(__file__).resolve().parent / "vendor" / "plotly-gl3d.min.js"
PLOTLY_VERSION = "4.1.1"
PLOTLY_SHA256 = "aab04dcd9c103a92b18723f8c837712fe820f325d0bcd2421e415e8124a75b9f"
#: Matplotlib's colours (tab10), so that the plotly figures match the book's others.
COLOURS = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2",
           "#7f7f7f", "#bcbd22", "#17becf")
#: Interaction options of every figure: no plotly logo; the figure follows the page width.
CONFIG = {"displaylogo": False, "responsive": True}


def write_plotly_js(folder, bundle=PLOTLY_BUNDLE) -> Path:
    """Copy the vendored plotly.js ``bundle`` to ``folder/plotly.min.js``; its path. A
    bundle whose SHA-256 is not :data:`PLOTLY_SHA256` is refused, nothing written."""
    data = Path(bundle).read_bytes()
    digest = hashlib.sha256(data).hexdigest()
    if digest != PLOTLY_SHA256:
        raise ValueError(f"{bundle} has SHA-256 {digest}, not the pinned {PLOTLY_SHA256} "
                         f"(plotly.js {PLOTLY_VERSION}'s gl3d bundle)")
    path = Path(folder) / PLOTLY_JS
    path.parent.mkdir(parents=True, exist_ok=True)
    partial = path.with_name(f"{PLOTLY_JS}.partial")
    partial.write_bytes(data)
    partial.replace(path)  # whole or not at all
    return path


def figure_html(fig: go.Figure, name: str, static: str = "../_static") -> str:
    """``fig`` as HTML for a page one folder below the book's root (``static`` is the
    ``_static`` folder relative to it), in a ``div`` with id ``plotly-<name>``."""
    if not name or not name.replace("-", "").isalnum():
        raise ValueError(f"figure name {name!r} must be letters, digits and '-'")
    return (f'<script src="{static}/{PLOTLY_JS}"></script>'
            + fig.to_html(include_plotlyjs=False, full_html=False, div_id=f"plotly-{name}",
                          config=CONFIG))


def mixture_path(space, models, pair, coefficients):
    """Where ``space.locate`` and ``space.embed`` put the mixtures of the proto symbols
    ``pair`` (two names of ``models``) at each first-model ``coefficients`` c (weights
    c and 1 - c): ``(located (K, 3), embedded (K, 3))``."""
    names = list(space.points_)
    missing = [p for p in pair if p not in names]
    if missing:
        raise ValueError(f"proto symbols {missing} are not in the space ({names})")
    located, embedded = [], []
    for c in coefficients:
        weights = np.zeros(len(names))
        weights[[names.index(p) for p in pair]] = c, 1.0 - c
        located.append(space.locate(weights))
        embedded.append(space.embed(interpolate([models[p] for p in pair], [c, 1.0 - c])))
    return np.array(located), np.array(embedded)


def _label(name: str) -> str:
    return name.replace("_", " ")


def proto_symbol_space_figure(space, paths, coefficients) -> go.Figure:
    """The anchors of a 3-D proto-symbol space (black), and per scenario of ``paths``
    (name -> ``(pair, located (K, 3), embedded (K, 3))`` at ``coefficients`` (K,)) the
    segment ``locate`` moves on, the curve ``embed`` traces, and a slider over c that
    moves both points."""
    coefficients = np.asarray(coefficients, dtype=float)
    if space.coordinates_.shape[1] != 3:
        raise ValueError(f"need a 3-D space, got {space.coordinates_.shape[1]} dimensions")
    points = np.array(list(space.points_.values()))
    fig = go.Figure(go.Scatter3d(
        x=points[:, 0], y=points[:, 1], z=points[:, 2], mode="markers+text",
        text=[_label(n) for n in space.points_], textposition="top center",
        marker={"size": 5, "color": "black"}, name="proto symbols"))
    moving = []
    for k, (name, (pair, located, embedded)) in enumerate(paths.items()):
        if len(located) != len(coefficients) or len(embedded) != len(coefficients):
            raise ValueError(f"{name}: {len(located)} located and {len(embedded)} embedded "
                             f"points for {len(coefficients)} coefficients")
        colour = COLOURS[k % len(COLOURS)]
        for kind, xyz, dash in (("locate", located, "solid"), ("embed", embedded, "dot")):
            fig.add_trace(go.Scatter3d(x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="lines",
                                       line={"color": colour, "dash": dash, "width": 3},
                                       name=f"{name}: {kind}", legendgroup=name))
        for kind, xyz, symbol in (("locate", located, "x"), ("embed", embedded, "circle")):
            moving.append((len(fig.data), xyz))
            fig.add_trace(go.Scatter3d(
                x=xyz[:1, 0], y=xyz[:1, 1], z=xyz[:1, 2], mode="markers",
                marker={"size": 6, "color": colour, "symbol": symbol}, legendgroup=name,
                name=f"{name}: {kind} at c ({_label(pair[0])})", showlegend=True))
    steps = [{"method": "restyle", "label": f"{c:g}",
              "args": [{"x": [xyz[i:i + 1, 0] for _, xyz in moving],
                        "y": [xyz[i:i + 1, 1] for _, xyz in moving],
                        "z": [xyz[i:i + 1, 2] for _, xyz in moving]},
                       [index for index, _ in moving]]}
             for i, c in enumerate(coefficients)]
    fig.update_layout(
        scene={"xaxis_title": "y<sub>1</sub>", "yaxis_title": "y<sub>2</sub>",
               "zaxis_title": "y<sub>3</sub>", "aspectmode": "data"},
        sliders=[{"steps": steps, "currentvalue": {"prefix": "c of the first primitive: "},
                  "pad": {"t": 10}}] if moving else [],
        legend={"orientation": "h", "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        margin={"l": 0, "r": 0, "t": 90, "b": 0}, height=620, template="plotly_white")
    return fig


def _cuboid(centre, size, colour, name, opacity):
    """A box ``size`` (3,) metres around ``centre`` (3,) as a plotly mesh."""
    corners = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)])
    corners = np.asarray(centre, dtype=float) + corners * np.asarray(size, dtype=float) / 2
    # Two triangles per face of the cube whose corners are numbered by (sx, sy, sz) bits.
    faces = np.array([[0, 1, 3], [0, 3, 2], [4, 6, 7], [4, 7, 5], [0, 4, 5], [0, 5, 1],
                      [2, 3, 7], [2, 7, 6], [0, 2, 6], [0, 6, 4], [1, 5, 7], [1, 7, 3]])
    return go.Mesh3d(x=-corners[:, 0], y=corners[:, 1], z=corners[:, 2], i=faces[:, 0],
                     j=faces[:, 1], k=faces[:, 2], color=colour, opacity=opacity, name=name,
                     showlegend=True, flatshading=True)


def pose_figure(body, angles, box, centre, stand=None) -> go.Figure:
    """``body`` in the posture of its recorded joint ``angles`` (rad; the body's own
    columns), its kinematic tree (joint origins joined) and palms, with ``box`` (a
    :class:`robot.grasp.Box`) at ``centre`` (3,) metres on ``stand`` (a
    :class:`robot.grasp.Stand` or None). Forward (-x) points along the plot's x."""
    segments, palms = _skeleton(body, body.configuration(np.asarray(angles, dtype=float)))
    xyz = np.full((3 * len(segments), 3), np.nan)
    xyz[0::3], xyz[1::3] = segments[:, 0], segments[:, 1]
    fig = go.Figure(go.Scatter3d(x=-xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], mode="lines",
                                 line={"color": COLOURS[0], "width": 5}, name="iCub"))
    fig.add_trace(go.Scatter3d(x=-palms[:, 0], y=palms[:, 1], z=palms[:, 2], mode="markers",
                               marker={"size": 5, "color": COLOURS[3]}, name="palms"))
    fig.add_trace(_cuboid(centre, box.size, COLOURS[1], "box", 0.6))
    if stand is not None:
        bottom = float(centre[2]) - box.size[2] / 2
        fig.add_trace(_cuboid([*stand.position, bottom / 2], [*stand.top, bottom], "#999999",
                              "stand", 0.5))
    fig.update_layout(
        scene={"xaxis_title": "forward (m)", "yaxis_title": "y, right (m)",
               "zaxis_title": "z (m)", "aspectmode": "data",
               "camera": {"eye": {"x": 2.0, "y": -2.6, "z": 1.0}}},
        legend={"orientation": "h", "y": 1.0, "yanchor": "bottom"},
        margin={"l": 0, "r": 0, "t": 30, "b": 0},
        height=560, template="plotly_white")
    return fig


def grasp_pose_figure(scene, motion, value, body=None) -> go.Figure:
    """:func:`pose_figure` of the iCub (``body``, default :func:`robot.icub.load_icub`) at
    the forward-kinematics grasp instant of ``motion`` (:func:`robot.estimate.estimate_grasp`:
    the commanded posture, not the simulated one), on the box and stand that ``scene`` (a
    :class:`~replication.huang.scenarios.ScenarioScene`) gives the width or height ``value``
    (metres)."""
    body = body if body is not None else load_icub()
    grasp = estimate_grasp(body, motion.trajectory, motion.times).grasp_time
    k = min(int(np.searchsorted(motion.times, grasp)), len(motion.times) - 1)
    box, centre = scene.placement(value)
    return pose_figure(body, motion.trajectory[k], box, centre, scene.stand(centre))


def _scatter(xyz, name, **style):
    xyz = np.asarray(xyz, dtype=float).reshape(-1, 3)
    return go.Scatter3d(x=xyz[:, 0], y=xyz[:, 1], z=xyz[:, 2], name=name, **style)


def labelled_space_figure(anchors, labels, groups=None, paths=None,
                          title="MDS") -> go.Figure:
    """A labelled 3-D space (chapter 13's): ``anchors`` (name -> (3,)) in black with their
    ``labels`` (name -> text); ``groups`` (name -> ``(points (n, 3), symbol)``, plotly
    marker symbols) as markers, one colour each; ``paths`` (name -> ``(K, 3)``) as lines
    with a marker per step, from the first point to the last (an arrowhead-free quiver)."""
    missing = sorted(set(anchors) - set(labels))
    if missing:
        raise ValueError(f"anchors {missing} have no label")
    fig = go.Figure(_scatter(list(anchors.values()), "proto symbols", mode="markers+text",
                             text=[labels[n] for n in anchors], textposition="top center",
                             marker={"size": 6, "color": "black"}))
    for k, (name, (points, symbol)) in enumerate((groups or {}).items()):
        fig.add_trace(_scatter(points, name, mode="markers", marker={
            "size": 5, "symbol": symbol, "color": COLOURS[k % len(COLOURS)]}))
    for k, (name, path) in enumerate((paths or {}).items()):
        colour = COLOURS[(len(groups or {}) + k) % len(COLOURS)]
        fig.add_trace(_scatter(path, name, mode="lines+markers",
                               line={"color": colour, "width": 4},
                               marker={"size": 3, "color": colour}))
    fig.update_layout(
        scene={"xaxis_title": f"{title} 1", "yaxis_title": f"{title} 2",
               "zaxis_title": f"{title} 3", "aspectmode": "cube"},
        legend={"orientation": "h", "y": 1.0, "yanchor": "bottom", "font": {"size": 11}},
        margin={"l": 0, "r": 0, "t": 90, "b": 0}, height=620, template="plotly_white")
    return fig


def _cloud_traces(elements, reference, side, selves, limit_deg, target):
    """The traces of one leg's element cloud (see :func:`element_cloud_figure`): the self
    motions as one line broken between motions, the human's mean, the elements by area."""
    from replication.inamura import development_study as study

    if side not in study.LEG_COLUMNS:
        raise ValueError(f"side must be one of {sorted(study.LEG_COLUMNS)}; got {side!r}")
    traces = []
    if len(selves):
        gap = np.full((1, 3), np.nan)
        lines = np.vstack([np.vstack([study.leg_points(m, side), gap]) for m in selves])
        traces.append(_scatter(lines, f"self (accepted, {len(selves)})", mode="lines",
                               line={"color": COLOURS[1], "width": 1}, opacity=0.5))
    traces.append(_scatter(study.leg_points(reference, side), "human (mean)", mode="lines",
                           line={"color": "black", "width": 4}))
    points = study.leg_points(study.target_elements(elements, target), side)
    in_a, in_b = study.areas(elements, reference, side, limit_deg, target=target)
    other = np.setdiff1d(np.arange(len(points)), np.union1d(in_a, in_b))
    for name, index, colour, symbol in (("elements", other, COLOURS[0], "circle"),
                                        (f"area A ({len(in_a)})", in_a, COLOURS[2], "diamond"),
                                        (f"area B ({len(in_b)})", in_b, COLOURS[3], "square")):
        traces.append(_scatter(points[index], name, mode="markers",
                               marker={"size": 4, "color": colour, "symbol": symbol}))
    return traces


def element_cloud_figure(panels, reference, limit_deg=None, target=None) -> go.Figure:
    """Inamura's Fig. 6/7, to turn, one panel at a time (a menu picks it; the first is
    shown first). ``panels``: title -> ``(elements, side, selves)``: the ``target``
    behaviour's motion elements of one leg (``side`` "l" or "r") in (hip pitch, knee,
    ankle pitch) degrees, those of areas A and B marked
    (:func:`replication.inamura.development_study.areas`), with the human's mean
    ``reference`` motion and the accepted self motions ``selves``. ``limit_deg`` and
    ``target`` default to the study's knee limit and the stepping."""
    from replication.inamura import development_study as study

    if not panels:
        raise ValueError("no panels to show")
    limit_deg = study.KNEE_LIMIT_DEG if limit_deg is None else limit_deg
    target = study.STEP if target is None else target
    fig, owner, axes = go.Figure(), [], {}
    for k, (title, (elements, side, selves)) in enumerate(panels.items()):
        for trace in _cloud_traces(elements, reference, side, selves, limit_deg, target):
            trace.visible = k == 0
            fig.add_trace(trace)
            owner.append(k)
        joints = zip("xyz", ("hip pitch", "knee", "ankle pitch"), strict=True)
        axes[title] = {f"scene.{axis}axis.title.text": f"{side} {joint} (deg)"
                       for axis, joint in joints}
    buttons = [{"method": "update", "label": title,
                "args": [{"visible": [o == k for o in owner]}, axes[title]]}
               for k, title in enumerate(panels)]
    fig.update_layout(axes[next(iter(panels))])
    fig.update_layout(
        updatemenus=[{"buttons": buttons, "direction": "down", "x": 0, "xanchor": "left",
                      "y": 1.0, "yanchor": "bottom", "showactive": True}]
        if len(panels) > 1 else [],
        legend={"orientation": "h", "y": 0.0, "yanchor": "top", "font": {"size": 11}},
        margin={"l": 0, "r": 0, "t": 40, "b": 0}, height=600, template="plotly_white")
    return fig


def _write_js(app, exception):
    if exception is None and app.builder.format == "html":
        write_plotly_js(Path(app.outdir) / "_static")


def setup(app):
    """The Sphinx extension: the vendored plotly.js into the built HTML's ``_static``."""
    app.connect("build-finished", _write_js)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
