"""The browser check: headless Chromium opens every built chapter of the book.

A page fails if it is missing, if an image it shows (or a figure its notebook stores) is
missing, if any math is left untypeset or in error, or if it loads anything from the
network. Screenshots go to ``book/_build/screenshots/``. Needs the built book
(``make book``; ``make test`` builds it first) and Chromium (``apt-get install chromium``).
"""

import configparser
import re
import shutil
import struct
import subprocess
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from urllib.parse import unquote, urlparse

import nbformat
import pytest
import yaml
from jupyter_cache import get_cache

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "book" / "_build" / "html"
NOTEBOOK_CACHE = ROOT / "book" / "_build" / ".jupyter_cache"
SCREENSHOTS = ROOT / "book" / "_build" / "screenshots"
WINDOW = (1280, 1600)
FLAGS = [
    "--headless", "--no-sandbox", "--disable-gpu", "--disable-background-networking",
    "--disable-component-update", "--disable-sync", "--no-first-run", "--hide-scrollbars",
    "--host-resolver-rules=MAP * ~NOTFOUND",  # nothing may come from the network
    f"--window-size={WINDOW[0]},{WINDOW[1]}", "--virtual-time-budget=5000",
]
MATH = re.compile(r'<(?:span|div) class="math notranslate nohighlight"[^>]*>\s*(<mjx-container)?')
IMAGE = re.compile(r'<img\b[^>]*\bsrc="([^"]+)"')
REMOTE = re.compile(r'<(?:script|link|img)\b[^>]*\b(?:src|href)="(?:https?:)?//')


def find_chromium() -> str:
    """The Chromium executable; a clear failure, never a skip, when it is not installed."""
    for name in ("chromium", "chromium-browser", "google-chrome"):
        if found := shutil.which(name):
            return found
    pytest.fail("Chromium is missing: the browser check needs it. Install it with "
                "`apt-get install chromium` (Debian/Ubuntu), then re-run `make test`.")


def chapters() -> list[str]:
    toc = yaml.safe_load((ROOT / "book" / "_toc.yml").read_text())
    return [toc["root"], *(entry["file"] for entry in toc["chapters"])]


def render(chromium: str, chapter: str) -> tuple[str, Path]:
    """The page's DOM after its scripts ran, and a screenshot of it, from one Chromium run
    (a second run for the screenshot if this Chromium does one thing per run)."""
    url = (HTML / f"{chapter}.html").as_uri()
    shot = SCREENSHOTS / f"{Path(chapter).name}.png"
    shot.unlink(missing_ok=True)
    dom = subprocess.run([chromium, *FLAGS, "--dump-dom", f"--screenshot={shot}", url],
                         capture_output=True, text=True, timeout=120, check=True).stdout
    if not shot.is_file():
        subprocess.run([chromium, *FLAGS, f"--screenshot={shot}", url], capture_output=True,
                       timeout=120, check=True)
    return dom, shot


@pytest.fixture(scope="module")
def pages():
    """Every chapter rendered (two Chromium processes at a time), keyed by toc entry."""
    chromium = find_chromium()
    missing = [c for c in chapters() if not (HTML / f"{c}.html").is_file()]
    assert not missing, f"pages not built: {missing}; run `make book` first"
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    with ThreadPoolExecutor(max_workers=2) as pool:
        rendered = pool.map(lambda c: render(chromium, c), chapters())
        return dict(zip(chapters(), rendered, strict=True))


def test_missing_chromium_fails_saying_what_to_install(monkeypatch):
    monkeypatch.setenv("PATH", "")
    with pytest.raises(pytest.fail.Exception, match="apt-get install chromium"):
        find_chromium()


def test_index_redirects_to_the_first_chapter():
    assert f'url={chapters()[0]}.html' in (HTML / "index.html").read_text()


@pytest.mark.parametrize("chapter", chapters())
def test_chapter_renders(pages, chapter):
    dom, shot = pages[chapter]
    assert "<h1" in dom, f"{chapter}: no title in the rendered page"
    assert not REMOTE.search(dom), f"{chapter} loads from the network: {REMOTE.search(dom)[0]}"

    math = MATH.findall(dom)
    assert all(math), f"{chapter}: {math.count('')} of {len(math)} math elements untypeset"
    for error in ("<mjx-merror", 'mathcolor="red"'):
        assert error not in dom, f"{chapter}: MathJax error {error!r}"

    page = HTML / f"{chapter}.html"
    images = [Path(unquote(urlparse(src).path)) for src in IMAGE.findall(dom)]
    images = [img if img.is_absolute() else page.parent / img for img in images]
    absent = [str(img) for img in images if not img.is_file() or img.stat().st_size == 0]
    assert not absent, f"{chapter}: missing images {absent}"
    stored = sum("image/png" in output.get("data", {})
                 for cell in nbformat.read(ROOT / f"{chapter}.ipynb", as_version=4).cells
                 if cell.cell_type == "code" for output in cell.outputs)
    figures = [img for img in images if "_images" in img.parts]
    assert len(figures) >= stored, f"{chapter}: {stored} stored figures, {len(figures)} shown"

    assert shot.is_file(), f"{chapter}: Chromium wrote no screenshot"
    header = shot.read_bytes()[:24]
    assert header[:8] == b"\x89PNG\r\n\x1a\n", f"{shot} is not a PNG"
    assert struct.unpack(">II", header[16:24]) == WINDOW


def test_the_front_page_shows_the_scorecard_and_the_robot(pages):
    """The book opens on the verdicts: the scorecard table with a link to each judging
    chapter, and a picture of the robot."""
    dom, _ = pages[chapters()[0]]
    assert chapters()[0] == "notebooks/00_front"
    assert "The verdicts" in dom and dom.count("<table") >= 1
    assert 'href="08_results.html' in dom and 'href="09_inamura_recognition.html' in dom
    assert len([src for src in IMAGE.findall(dom) if "_images" in src]) == 1


def test_chapter_one_has_typeset_math_and_its_figure(pages):
    """The checks above can fail: chapter 1 has math, a figure and tables to check."""
    dom, _ = pages["notebooks/01_introduction"]
    assert len(MATH.findall(dom)) >= 5
    assert len([src for src in IMAGE.findall(dom) if "_images" in src]) >= 1
    # the chapter map, the versions and the paper's four tables, shown with
    # display(Markdown(...)): rendered as tables only with nb_render_markdown_format: myst
    assert dom.count("<table") >= 6


def sanitisers():
    """The (regex, replacement) rules of nbval's tests/nbval_sanitize.cfg, in order."""
    config = configparser.ConfigParser(interpolation=None)
    config.read(ROOT / "tests" / "nbval_sanitize.cfg")
    return [(re.compile(config[name]["regex"]), config[name]["replace"])
            for name in config.sections()]


def shown(cell, rules) -> list[str]:
    """What a reader sees of a code cell's outputs, sanitised: each stream's text (streams of
    one name joined, as the page shows them), each result's text forms, each image counted."""
    parts, streams = [], {}
    for output in cell.outputs:
        if output.output_type == "stream":
            streams[output.name] = streams.get(output.name, "") + output.text
        elif output.output_type == "error":
            parts.append(f"error {output.ename}: {output.evalue}")
        else:
            data = output.get("data", {})
            parts += [f"{kind}: {data[kind]}" for kind in sorted(data)
                      if not kind.startswith("image/")]
            parts.append(f"{sum(k.startswith('image/') for k in data)} images")
    parts += [f"{name}: {text}" for name, text in sorted(streams.items())]
    for regex, replace in rules:
        parts = [regex.sub(replace, part) for part in parts]
    return parts


@pytest.mark.parametrize("chapter", chapters())
def test_the_book_shows_what_the_stored_notebook_shows(chapter):
    """The chapter as the book executed it (in CI from an empty results cache) has the stored
    notebook's outputs: no warning or message that appears only when results are computed
    rather than read (nbval re-runs the notebooks after the book, when they are read)."""
    stored = nbformat.read(ROOT / f"{chapter}.ipynb", as_version=4)
    try:
        _, executed = get_cache(NOTEBOOK_CACHE).merge_match_into_notebook(stored)
    except KeyError:
        pytest.fail(f"{chapter}: the book's notebook cache holds no execution of the stored "
                    "notebook; run `make book` first")
    rules = sanitisers()
    for k, (mine, book) in enumerate(zip(stored.cells, executed.cells, strict=True)):
        if mine.cell_type == "code":
            assert shown(book, rules) == shown(mine, rules), f"{chapter}, cell {k}"


# --- The book in a live browser: layout at two widths, a video, a figure that turns ---------

#: Window widths (CSS pixels) the book must fit: a phone and a desktop.
WIDTHS = (400, 1400)
#: Page weight limits (bytes): every page with what it loads, and the whole HTML.
PAGE_LIMIT, BOOK_LIMIT = 8_000_000, 60_000_000
#: The tags of a page that load a file, and their attributes that name it (a ``link`` loads
#: its ``href`` only as one of ``LOADED_RELS``; ``next``, ``search``... are mere links).
LOADING_TAG = re.compile(r"<(img|video|audio|source|track|script|iframe|embed|link)\b([^>]*)>")
ATTRIBUTE = re.compile(r'(?<![-\w])(src|poster|href|rel)="([^"]*)"')
LOADED_RELS = {"stylesheet", "preload", "modulepreload", "icon"}


class Browser:
    """Headless Chromium driven over the DevTools protocol (one page, one websocket)."""

    def __init__(self, chromium, folder):
        import json
        import urllib.request

        from websockets.sync.client import connect

        self._json, self._id = json, 0
        self.process = subprocess.Popen(
            [chromium, *[f for f in FLAGS if not f.startswith(("--window-size",
                                                                 "--virtual-time"))],
             "--remote-debugging-port=0", f"--user-data-dir={folder}", "--mute-audio",
             "--autoplay-policy=no-user-gesture-required", "about:blank"],
            stderr=subprocess.PIPE, text=True)
        for line in self.process.stderr:
            if line.startswith("DevTools listening on "):
                port = urlparse(line.split()[-1]).port
                break
        else:
            pytest.fail("Chromium printed no DevTools address")
        request = urllib.request.Request(f"http://127.0.0.1:{port}/json/new?about:blank",
                                         method="PUT")
        with urllib.request.urlopen(request, timeout=30) as response:
            target = json.load(response)
        self._connection = connect(target["webSocketDebuggerUrl"], max_size=2**26)
        self.socket = self._connection.__enter__()
        #: Every URL the open page requested (its document, scripts, styles, fonts...).
        self.requested = []
        self.send("Network.enable")

    def send(self, method, **params):
        self._id += 1
        self.socket.send(self._json.dumps({"id": self._id, "method": method,
                                           "params": params}))
        while True:
            message = self._json.loads(self.socket.recv(timeout=120))
            if message.get("method") == "Network.requestWillBeSent":
                self.requested.append(message["params"]["request"]["url"])
            if message.get("id") == self._id:
                if "error" in message:
                    raise RuntimeError(f"{method}: {message['error']}")
                return message.get("result", {})

    def evaluate(self, expression):
        """The value of a JavaScript ``expression`` (a promise is awaited)."""
        result = self.send("Runtime.evaluate", expression=expression, awaitPromise=True,
                           returnByValue=True)
        if "exceptionDetails" in result:
            raise RuntimeError(f"{expression[:60]}...: {result['exceptionDetails']}")
        return result["result"].get("value")

    def open(self, chapter, width, height=900):
        """Load ``chapter`` (a toc entry, or a page's path) in a window ``width`` CSS pixels
        wide, its scripts run; ``requested`` then lists what it loaded."""
        page = chapter if isinstance(chapter, Path) else HTML / f"{chapter}.html"
        self.send("Emulation.setDeviceMetricsOverride", width=width, height=height,
                  deviceScaleFactor=1, mobile=False)
        self.requested = []
        self.send("Page.navigate", url=page.as_uri())
        self.evaluate("new Promise(done => { const ready = () => document.readyState === "
                      "'complete' ? setTimeout(done, 1500) : setTimeout(ready, 100); "
                      "ready(); })")

    def close(self):
        self._connection.__exit__(None, None, None)
        self.process.terminate()
        self.process.wait(timeout=30)


@pytest.fixture(scope="module")
def browser(tmp_path_factory):
    chromium = find_chromium()
    assert (HTML / f"{chapters()[0]}.html").is_file(), "the book is not built: `make book`"
    driver = Browser(chromium, tmp_path_factory.mktemp("chromium"))
    yield driver
    driver.close()


#: What sticks out of the page sideways: the page's own width beyond the window, and every
#: element whose right edge passes the window's (elements inside a box that scrolls aside).
OVERFLOW = """(width => {
  const wide = [];
  const scrolls = e => { for (let p = e.parentElement; p; p = p.parentElement) {
    const o = getComputedStyle(p).overflowX;
    if (o === 'auto' || o === 'scroll' || o === 'hidden') return true; } return false; };
  for (const e of document.querySelectorAll('.bd-article *')) {
    const r = e.getBoundingClientRect();
    if (r.width > 0 && r.right > width + 1 && !scrolls(e))
      wide.push(e.tagName + '.' + e.className + ' ' + Math.round(r.right));
  }
  return {page: document.documentElement.scrollWidth, width, wide: wide.slice(0, 5)};
})"""


@pytest.mark.parametrize("width", WIDTHS)
@pytest.mark.parametrize("chapter", chapters())
def test_nothing_sticks_out_sideways(browser, chapter, width):
    browser.open(chapter, width)
    found = browser.evaluate(f"{OVERFLOW}({width})")
    assert found["page"] <= found["width"] and not found["wide"], (
        f"{chapter} at {width} px: page {found['page']} px wide, wider elements "
        f"{found['wide']}")


def test_the_front_page_shows_the_verdicts_before_any_code(browser):
    """At both widths the scorecard's table starts within the first two screens, and no
    code is shown above it (hidden inputs are closed: their code has no box)."""
    for width in WIDTHS:
        browser.open(chapters()[0], width)
        top = browser.evaluate(
            "(() => { const t = document.querySelector('.bd-article table'); "
            "const code = [...document.querySelectorAll('.bd-article .cell_input pre')]"
            ".filter(c => !c.closest('details:not([open])') && c.checkVisibility());"
            " return [t ? t.getBoundingClientRect().top + window.scrollY : null,"
            " code.length ? code[0].getBoundingClientRect().top + window.scrollY : null,"
            " window.innerHeight]; })()")
        table, code, height = top
        assert table is not None and table < 2 * height, f"{width} px: the table starts at {table}"
        assert code is None or code > table, f"{width} px: code at {code} above the table"


def test_a_video_plays(browser):
    browser.open("notebooks/06_box_sizes", 1400)
    state = browser.evaluate(
        "(async () => { const v = document.querySelector('video'); if (!v) return null;"
        " await v.play(); await new Promise(r => setTimeout(r, 1500));"
        " return {time: v.currentTime, ready: v.readyState, width: v.videoWidth,"
        " error: v.error && v.error.code}; })()")
    assert state is not None, "chapter 6 shows no video"
    assert state["error"] is None and state["ready"] >= 2 and state["time"] > 0, state
    assert state["width"] > 0


def test_a_3d_figure_renders_and_turns(browser):
    """Chapter 3's proto-symbol space: plotly loaded from _static, a WebGL canvas of the
    figure's size, and a camera move that the figure takes."""
    browser.open("notebooks/03_abstraction", 1400)
    state = browser.evaluate(
        "(async () => { const gd = document.getElementById('plotly-proto-symbol-space');"
        " if (!gd || typeof Plotly === 'undefined') return null;"
        " const canvas = gd.querySelector('canvas'); const before ="
        " JSON.stringify(gd._fullLayout.scene.camera.eye);"
        " await Plotly.relayout(gd, {'scene.camera.eye': {x: 0.1, y: 2.4, z: 0.3}});"
        " return {canvas: canvas ? [canvas.width, canvas.height] : null,"
        " traces: gd.querySelectorAll('.slider-container, .sliders').length,"
        " before, after: JSON.stringify(gd._fullLayout.scene.camera.eye)}; })()")
    assert state is not None, "no plotly figure (or plotly.js did not load)"
    assert state["canvas"] and min(state["canvas"]) > 100, state
    assert state["before"] != state["after"]


#: Pages with figures to turn, and the figures' names (``plotly-<name>`` div ids).
TURNABLE = {"notebooks/03_abstraction": ["proto-symbol-space"],
            "notebooks/06_box_sizes": ["grasp-pose"],
            "notebooks/12_mimesis_loop": ["element-clouds"],
            "notebooks/13_beyond_the_paper": ["labelled-space"]}


def test_the_figures_to_turn_are_all_the_books_plotly_figures():
    """:data:`TURNABLE` names every plotly figure of the built book, so the check below
    draws each of them with the plotly.js bundle the book ships."""
    found = {c: re.findall(r'<div id="plotly-([\w-]+)"',
                           (HTML / f"{c}.html").read_text(encoding="utf-8"))
             for c in chapters()}
    assert {c: names for c, names in found.items() if names} == TURNABLE


@pytest.mark.parametrize("chapter", sorted(TURNABLE))
def test_every_figure_to_turn_draws_on_a_canvas(browser, chapter):
    """Each plotly figure of the page has a WebGL canvas of its size with traces drawn, every
    trace of a type that the shipped (partial) plotly.js bundle holds, and a menu, where it
    has one, switches what is shown."""
    browser.open(chapter, 1400)
    for name in TURNABLE[chapter]:
        state = browser.evaluate(
            f"(async () => {{ const gd = document.getElementById('plotly-{name}');"
            " if (!gd || typeof Plotly === 'undefined') return null;"
            " const canvas = gd.querySelector('canvas');"
            " const types = [...new Set(gd.data.map(t => t.type || 'scatter'))];"
            " const bundled = Object.keys(Plotly.PlotSchema.get().traces);"
            " const shown = () => gd._fullData.filter(t => t.visible === true).length;"
            " const before = shown(); const menus = gd.layout.updatemenus || [];"
            " let after = before; if (menus.length) {"
            "  await Plotly.update(gd, ...menus[0].buttons.at(-1).args); after = shown(); }"
            " return {canvas: canvas ? [canvas.width, canvas.height] : null, before, after,"
            " menus: menus.length, types, missing: types.filter(t => !bundled.includes(t)),"
            " traces: gd.data.length}; })()")
        assert state is not None, f"{chapter}: no figure {name!r} (or plotly.js did not load)"
        assert state["canvas"] and min(state["canvas"]) > 100, (chapter, name, state)
        assert state["types"] and not state["missing"], (
            f"{chapter}, {name}: trace types {state['missing']} are not in the shipped bundle")
        assert state["before"] > 0, (chapter, name, state)
        if state["menus"]:
            assert state["after"] > 0 and state["after"] != state["before"], (name, state)


def referenced(page: Path) -> set[Path]:
    """The local files that ``page``'s tags load (:data:`LOADING_TAG`), query strings and
    fragments dropped: what a browser may fetch only later (a lazy image, a video's frames,
    a preload)."""
    files = set()
    for tag, attributes in LOADING_TAG.findall(page.read_text(encoding="utf-8")):
        values = dict(ATTRIBUTE.findall(attributes))
        if tag == "link":
            names = [values["href"]] if LOADED_RELS & set(values.get("rel", "").split()) else []
        else:
            names = [values[a] for a in ("src", "poster") if a in values]
        for name in names:
            url = urlparse(name)
            if not url.scheme and not url.netloc and url.path:
                files.add((page.parent / unquote(url.path)).resolve())
    return files


def page_weight(browser, page: Path) -> dict[Path, int]:
    """Bytes of each file that ``page`` loads, itself included, each once however many
    times or with whatever query string it is named: what the browser requested on opening
    it (scripts, style sheets, fonts, images, what scripts fetch) and what its tags load
    (:func:`referenced`). Remote files are not counted: pages must not load any
    (:func:`test_chapter_renders`)."""
    browser.open(page, 1400)
    files = {page.resolve(), *referenced(page)}
    files |= {Path(unquote(urlparse(url).path)).resolve() for url in browser.requested
              if url.startswith("file:")}
    return {f: f.stat().st_size for f in files if f.is_file()}


def test_page_weight_counts_every_file_a_page_loads_once(browser, tmp_path):
    """A known answer: styles, scripts and a preload named with query strings, a script
    named twice, a font that a style sheet loads, a script that a script adds, a lazy image,
    a video and its poster; a link to another page is not loaded."""
    sizes = {"s.css": 0, "p.js": 301, "a.js": 302, "dyn.js": 0, "late.js": 303,
             "f.woff2": 304, "i.png": 305, "poster.png": 306, "v.mp4": 307, "next.html": 10**6}
    (tmp_path / "s.css").write_text("@font-face {font-family: F; src: url(f.woff2);} "
                                    "body {font-family: F;}")
    (tmp_path / "dyn.js").write_text("const s = document.createElement('script'); "
                                     "s.src = 'late.js'; document.head.appendChild(s);")
    for name, size in sizes.items():
        if size:
            (tmp_path / name).write_bytes(b" " * size)
    page = tmp_path / "page.html"
    page.write_text(
        '<html><head><link rel="stylesheet" href="s.css?v=1">'
        '<link rel="preload" as="script" href="p.js?digest=2">'
        '<link rel="next" href="next.html"><script src="a.js?v=3"></script>'
        '<script src="a.js#again"></script><script src="dyn.js"></script></head>'
        '<body><p>text</p><div style="height: 5000px"></div>'
        '<img loading="lazy" src="i.png?x=1"><video poster="poster.png" preload="none">'
        '<source src="v.mp4" type="video/mp4"></video></body></html>')
    weights = page_weight(browser, page)
    assert {f.name for f in weights} == {"page.html", *sizes} - {"next.html"}
    assert sum(weights.values()) == page.stat().st_size + sum(
        f.stat().st_size for f in tmp_path.iterdir() if f.name not in ("page.html", "next.html"))


def test_page_weight(browser):
    total = sum(f.stat().st_size for f in HTML.rglob("*") if f.is_file())
    assert total < BOOK_LIMIT, f"the built HTML weighs {total / 1e6:.1f} MB"
    heavy = {c: sum(page_weight(browser, HTML / f"{c}.html").values()) for c in chapters()}
    over = {c: f"{w / 1e6:.1f} MB" for c, w in heavy.items() if w > PAGE_LIMIT}
    assert not over, f"pages over {PAGE_LIMIT / 1e6:.0f} MB: {over}"
