"""The book's videos: which trials are shown (replication.book.videos), names, files and HTML
(replication.book.media)."""

from pathlib import Path
from types import SimpleNamespace

import imageio.v3 as iio
import numpy as np
import pytest

from replication.book import media, videos
from robot.video import encode_mp4


def run(reasons, seed=0):
    """A stand-in training run: a motion and its trials' reasons by value (metres)."""
    motion = SimpleNamespace(coefficients=np.array([0.5, 0.5]), seed=seed)
    return SimpleNamespace(motion=motion, results={v: SimpleNamespace(reason=r)
                                                   for v, r in reasons.items()})


def test_the_first_success_then_the_first_of_each_failure_in_reason_order():
    result = SimpleNamespace(
        training=[run({0.30: "slipped", 0.20: "lifted", 0.10: "no contact"}, seed=0),
                  run({0.20: "lifted", 0.40: "out of reach", 0.25: "tilted"}, seed=1)],
        testing=[SimpleNamespace(motion=run({}).motion, target=0.22,
                                 trial=SimpleNamespace(reason="dropped"))])
    picks = videos.trial_picks(result)
    assert [p.reason for p in picks] == ["lifted", "no contact", "dropped", "slipped", "tilted"]
    assert [(p.row, p.value, p.motion.seed) for p in picks[:2]] == [("training", 0.20, 0),
                                                                    ("training", 0.10, 0)]
    assert picks[2].row == "testing" and picks[2].value == 0.22
    assert "out of reach" in videos.UNSHOWN  # no trial was simulated: nothing to render


def test_an_unknown_reason_is_named():
    result = SimpleNamespace(training=[run({0.2: "levitated"})], testing=[])
    with pytest.raises(ValueError, match=r"\['levitated'\] are none of robot.grasp.REASONS"):
        videos.trial_picks(result)


def test_names_and_captions():
    assert videos.slug("not in the palms") == "not-in-the-palms"
    assert videos.value_text("size", 0.165) == "a 16.5 cm wide box"
    assert videos.value_text("height", 0.7451) == "a box centred 74.5 cm above the floor"
    with pytest.raises(ValueError, match="quantity 'mass'"):
        videos.value_text("mass", 1.0)


def test_side_by_side_holds_the_shorter_sequences_last_frame():
    left = np.zeros((3, 4, 6, 3), np.uint8)
    right = np.full((1, 4, 6, 3), 7, np.uint8)
    both = videos.side_by_side(left, right)
    assert both.shape == (3, 4, 12, 3)
    assert (both[:, :, 6:] == 7).all() and (both[:, :, :6] == 0).all()
    with pytest.raises(ValueError, match="differ in size"):
        videos.side_by_side(left, np.zeros((1, 4, 8, 3), np.uint8))


def test_clips_are_written_under_their_names_and_embedded_as_videos(tmp_path):
    frames = np.full((3, 60, 80, 3), 128, np.uint8)
    clips = [videos.Clip("size-lifted", "lifted: <a> 16 cm box", encode_mp4(frames, 5))]
    html = media.publish(clips, folder=tmp_path)
    assert iio.imread(tmp_path / "size-lifted.mp4", plugin="FFMPEG").shape == frames.shape
    assert '<video controls muted playsinline preload="metadata" ' \
           'src="../_static/videos/size-lifted.mp4"' in html
    assert "lifted: &lt;a&gt; 16 cm box" in html and html.count("<video") == 1
    for bad in ("a/b", "", "Size lifted"):
        with pytest.raises(ValueError, match="not a unique plain file name"):
            media.write_clips([videos.Clip(bad, "", b"")], tmp_path)
    with pytest.raises(ValueError, match="'x' is not a unique"):
        media.write_clips([videos.Clip("x", "", b""), videos.Clip("x", "", b"")], tmp_path)


def test_a_full_table_is_written_whole_and_offered_for_download(tmp_path):
    import csv

    rows = [{"c": 0.2, "lift (cm)": 3.5, "seeds": 5}, {"c": 0.8, "lift (cm)": None, "seeds": 4}]
    link = media.table_file("size-training", rows, folder=tmp_path)
    assert link == ("Every column, 2 rows: {download}`size-training.csv "
                    "<../_static/tables/size-training.csv>`.")
    with (tmp_path / "size-training.csv").open(newline="") as handle:
        back = list(csv.DictReader(handle))
    assert [list(r) for r in back] == [["c", "lift (cm)", "seeds"]] * 2
    assert back[0]["lift (cm)"] == "3.5" and back[1]["seeds"] == "4"
    with pytest.raises(ValueError, match="table name 'a b' is not a plain"):
        media.table_file("a b", rows, folder=tmp_path)
    with pytest.raises(ValueError, match="table 'empty' has no rows"):
        media.table_file("empty", [], folder=tmp_path)


def test_a_narrow_table_shows_the_kept_columns_and_offers_them_all(tmp_path):
    header = ["a", "b", "c"]
    text = media.narrow_table("t", header, [(1, 2.345, "x"), (3, 4.0, "y")], ["c", "b"],
                              decimals=[0, 1, 0], folder=tmp_path)
    table, link = text.split("\n\n")
    assert table.splitlines() == ["| c | b |", "|---|---|", "| x | 2.3 |", "| y | 4.0 |"]
    assert link.startswith("Every column, 2 rows: {download}`t.csv")
    assert (tmp_path / "t.csv").read_text().splitlines()[0] == "a,b,c"
    with pytest.raises(ValueError, match=r"columns \['d'\] are not in the header"):
        media.narrow_table("t", header, [(1, 2, 3)], ["d"], folder=tmp_path)
    with pytest.raises(ValueError, match=r"columns \['of'\] appear more than once"):
        media.narrow_table("t", ["a", "of", "b", "of"], [(1, 2, 3, 4)], ["a"], folder=tmp_path)


def test_full_tables_round_floats_to_a_fixed_number_of_decimals(tmp_path):
    media.table_file("r", [{"x": 1 / 3, "n": 7}], folder=tmp_path)
    assert (tmp_path / "r.csv").read_text().splitlines() == ["x,n", "0.3333,7"]


def test_the_clips_go_into_the_book_s_static_folder():
    # The path the embedded HTML points at ("../_static/videos/..." from a chapter).
    root = Path(__file__).resolve().parents[2]
    assert media.VIDEOS == root / "book" / "_static" / "videos"
    assert (root / "book" / "_config.yml").is_file()


def test_a_photo_is_a_jpeg_at_twice_the_figures_pixels_shown_at_its_width():
    import io

    import matplotlib.pyplot as plt
    from PIL import Image

    fig, ax = plt.subplots(figsize=(4, 2), dpi=100)
    ax.set_axis_off()
    ax.imshow(np.zeros((20, 40, 3), np.uint8))
    fig.subplots_adjust(0, 0, 1, 1)
    shown = media.photo(fig)
    picture = Image.open(io.BytesIO(shown.data))
    assert picture.format == "JPEG"
    # 4 in at 2 x 100 dpi, and the tight bounding box's 0.1 in a side
    assert 800 <= picture.width <= 840 and shown.width == round(picture.width / 2)
    assert not plt.fignum_exists(fig.number)  # closed: the notebook shows it once
    with pytest.raises(ValueError, match="JPEG quality must be in 1..95; got 0"):
        media.photo(plt.figure(), quality=0)
