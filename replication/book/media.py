"""The book's media on its pages: videos and full tables, written under fixed names into
the book's ``_static``; a video embedded with ``<video controls>``, a table linked for
download beside the columns the page shows.

Pictures of MuJoCo renders go to the page as JPEG (:func:`photo`): as PNG, a figure of
renders large enough to read weighs several times as much.

The clips themselves (:class:`replication.book.videos.Clip`: a name, a caption and MP4 bytes)
are rendered and cached by :mod:`replication.book.videos`; this module only writes and shows
them, so editing it recomputes nothing.
"""

from __future__ import annotations

import html
import io
import os
import re
from pathlib import Path

import matplotlib.pyplot as plt

from replication.pipeline.notebook import markdown_table
from replication.pipeline.output import write_csv

#: Where the book's videos are written: its ``_static`` (copied into the built HTML).
VIDEOS = Path(__file__).resolve().parents[2] / "book" / "_static" / "videos"
#: Where the full tables are written.
TABLES = VIDEOS.parent / "tables"
#: Decimals of a full table's floats: finer than any page shows, coarser than the last
#: digits that differ between processors.
CSV_DECIMALS = 4
#: JPEG quality of :func:`photo` (1-95): renders show no artefacts at this quality.
JPEG_QUALITY = 80
#: A clip or table name: lower-case words of letters and digits joined by "-".
PLAIN = re.compile(r"[a-z0-9]+(-[a-z0-9]+)*")


def write_clips(clips, folder=VIDEOS) -> list[Path]:
    """Write each clip as ``folder/<name>.mp4``; returns the paths. A clip name that is
    not a plain file name (``/``, empty, or repeated) is a ValueError naming it."""
    names = [clip.name for clip in clips]
    for clip in clips:
        if not PLAIN.fullmatch(clip.name) or names.count(clip.name) > 1:
            raise ValueError(f"clip name {clip.name!r} is not a unique plain file name")
    folder = Path(folder)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for clip in clips:
        path = folder / f"{clip.name}.mp4"
        partial = path.with_name(f".{path.name}.{os.getpid()}")
        partial.write_bytes(clip.data)
        partial.replace(path)  # whole or not at all, also when two chapters write one clip
        paths.append(path)
    return paths


def video_html(src: str, caption: str) -> str:
    """A ``<figure>`` with a ``<video controls>`` of ``src`` (a URL relative to the page) at
    its own size, never wider than the page (the book's CSS), and its caption."""
    return (f'<figure class="mimesis-video"><video controls muted playsinline '
            f'preload="metadata" src="{html.escape(src)}"></video>'
            f"<figcaption>{html.escape(caption)}</figcaption></figure>")


def publish(clips, folder=VIDEOS) -> str:
    """Write ``clips`` into ``folder`` (:func:`write_clips`) and return the HTML that shows
    them side by side, for a page one folder below the book's root."""
    paths = write_clips(clips, folder)
    return ('<div class="mimesis-videos">'
            + "".join(video_html(f"../_static/videos/{path.name}", clip.caption)
                      for path, clip in zip(paths, clips, strict=True)) + "</div>")


def table_file(name: str, rows: list[dict], folder=TABLES) -> str:
    """Write ``rows`` (dicts with the same keys; floats to :data:`CSV_DECIMALS`) whole to
    ``folder/<name>.csv`` and return the MyST line that offers it for download from a
    chapter page (a page one folder below the book's root)."""
    if not PLAIN.fullmatch(name):
        raise ValueError(f"table name {name!r} is not a plain file name")
    if not rows:
        raise ValueError(f"table {name!r} has no rows to write")
    rows = [{k: round(v, CSV_DECIMALS) if isinstance(v, float) else v for k, v in r.items()}
            for r in rows]
    path = write_csv(Path(folder) / f"{name}.csv", rows)
    return (f"Every column, {len(rows)} rows: {{download}}`{path.name} "
            f"<../_static/tables/{path.name}>`.")


def narrow_table(name: str, header, rows, keep, decimals=2, folder=TABLES) -> str:
    """The Markdown table of the columns ``keep`` (names of ``header``) of ``rows``
    (sequences, one cell per column; floats rounded to ``decimals``, one number or one per
    column of ``header``), then the line offering every column for download
    (:func:`table_file`). A ValueError names a kept column not in ``header`` and a column
    ``header`` names twice (the file would keep one of them)."""
    header = list(header)
    repeated = sorted({k for k in header if header.count(k) > 1})
    if repeated:
        raise ValueError(f"columns {repeated} appear more than once in the header {header}")
    unknown = [k for k in keep if k not in header]
    if unknown:
        raise ValueError(f"columns {unknown} are not in the header {header}")
    decimals = [decimals] * len(header) if isinstance(decimals, int) else list(decimals)
    index = [header.index(k) for k in keep]
    shown = markdown_table(list(keep), [[row[i] for i in index] for row in rows],
                           decimals=[decimals[i] for i in index])
    full = table_file(name, [dict(zip(header, row, strict=True)) for row in rows], folder)
    return f"{shown}\n\n{full}"


def photo(fig, quality=JPEG_QUALITY, scale=2):
    """``fig`` (a matplotlib figure of pictures, closed here) as a JPEG for a notebook:
    an ``IPython.display.Image`` at ``scale`` times the figure's pixels, shown at its own
    width (sharp on a screen of ``scale`` device pixels a pixel)."""
    from IPython.display import Image

    if not 1 <= quality <= 95:
        raise ValueError(f"JPEG quality must be in 1..95; got {quality!r}")
    from PIL import Image as Picture

    buffer = io.BytesIO()
    fig.savefig(buffer, format="jpeg", dpi=scale * fig.dpi, bbox_inches="tight",
                pil_kwargs={"quality": quality})
    plt.close(fig)
    width = Picture.open(io.BytesIO(buffer.getvalue())).width
    return Image(data=buffer.getvalue(), format="jpeg", width=round(width / scale))
