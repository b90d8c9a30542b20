"""The built book in a real browser: headless Chromium, no network, a 1280 px window.

Opens every page of the HTML build (``BOOK_HTML``, which ``make test`` sets to
the build it just made; without it the book is built into a temporary folder)
and checks what a reader sees:

- on every page: math rendered by the book's own MathJax (no raw ``\\(``,
  ``\\[`` or ``$$`` left), every image loaded, every internal link and anchor
  resolves, no script, style or image fetched from the network;
- on the pages of converted chapters (tests/book.py CONVERTED), the landing
  page and the API reference (``api.html``): nothing wider than the text
  column (tables, code, figures, outputs, equations), no figure fingerprint or
  glue check line visible, no ``NaN``, no ``...`` cut in a table, figures shown
  at their drawn size and stored at twice it (on the API page the word ``NaN``
  is documentation, not a value). ``FRICTIONLIB_BROWSER_ALL=1`` applies these
  to every page (to survey the chapters not yet converted).

Every screen, at 1280 px and at a phone's 390 px (:data:`WIDTHS`), on every page:
the page itself never scrolls sideways (``scrollWidth`` of the document within
the window: a wide table scrolls inside its own box, long code and math wrap or
scroll in place); every table caption, once scrolled to, lies inside the
window's width and inside any box that clips it; every table whose columns run
past the window sits in a box that scrolls to them; the page title and the
sidebar hold no TeX (no ``\\`` or ``\\(``); every image has alt text, not a file
name or a hash, taken from its figure's caption.

Chromium is Debian's ``chromium`` and ``chromium-driver`` (``.ci/run`` installs
them). Where they are missing the test skips and says so; in CI (``CI=true``)
it fails instead.
"""
from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path
from urllib.parse import unquote, urlsplit

import pytest

from book import CONVERTED, ROOT
from frictionlib.book import style

CHROMIUM_FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync",
                  "--window-size=1280,1000",
                  # no network: names do not resolve, and every http(s) request goes to a dead proxy
                  "--host-resolver-rules=MAP * ~NOTFOUND", "--proxy-server=127.0.0.1:9"]
#: the window widths every page is checked at: the desktop the figure style is drawn for, and a phone
WIDTHS = (1280, 390)
#: index.html only redirects to intro.html (checked by test_the_book_has_its_pages)
SKIPPED_PAGES = {"genindex.html", "search.html", "index.html"}
#: the library's API reference (api.md), the book's last page, outside the numbered chapters
API_PAGE = "api.html"
FINGERPRINT = re.compile(r"(\b[xy]\(n=\d+ mean=|\bn=\d+ mean=\S+ rms=|\bimage: n=\d+)")
GLUE_CHECK = re.compile(r"^glue [A-Za-z]\w* = ", re.M)
RAW_TEX = re.compile(r"\\\(|\\\[|\$\$")

# What the page shows once MathJax has typeset it and every image has settled.
COLLECT_JS = r"""
const done = arguments[arguments.length - 1];
const sleep = ms => new Promise(r => setTimeout(r, ms));
const settle = async () => {
  while (document.readyState !== 'complete') { await sleep(50); }
  // MathJax loads deferred; give it 10 s to start before judging the page's math
  for (let t = 0; t < 200 && !(window.MathJax && MathJax.startup && MathJax.startup.promise); t++) {
    await sleep(50);
  }
  if (window.MathJax && MathJax.startup && MathJax.startup.promise) { await MathJax.startup.promise; }
  await Promise.all([...document.images].map(i => i.complete ? null :
      new Promise(r => { i.addEventListener('load', r); i.addEventListener('error', r); })));
  const art = document.querySelector('article.bd-article');
  const acs = getComputedStyle(art), ar = art.getBoundingClientRect();
  const left = ar.left + parseFloat(acs.paddingLeft), right = ar.right - parseFloat(acs.paddingRight);
  const describe = el => el.tagName.toLowerCase() + (el.className && typeof el.className === 'string' ?
      '.' + el.className.trim().split(/\s+/).slice(0, 2).join('.') : '') + ' "' +
      [...(el.innerText || el.getAttribute('src') || '').trim()].slice(0, 60).join('').replace(/\s+/g, ' ') + '"';
  const wide = [];
  const selector = 'table, pre, img, figure, .cell_output, .output, div.math, mjx-container[display="true"], ' +
      '.pst-scrollable-table-container, div.highlight, p, li, dl, blockquote';
  for (const el of art.querySelectorAll(selector)) {
    const b = el.getBoundingClientRect();
    if (b.width === 0 || b.height === 0) continue;
    const ox = getComputedStyle(el).overflowX;
    const scrolls = ['auto', 'scroll', 'hidden'].includes(ox) && el.scrollWidth > el.clientWidth + 1;
    if (b.left < left - 1 || b.right > right + 1 || scrolls) {
      wide.push(describe(el) + ` is ${Math.round(Math.max(b.width, el.scrollWidth))} px wide`);
    }
  }
  const figure = art.querySelector('figure');
  let figureWidth = null;
  if (figure) {
    const fcs = getComputedStyle(figure);
    figureWidth = figure.getBoundingClientRect().width - parseFloat(fcs.paddingLeft) - parseFloat(fcs.paddingRight);
  }
  const images = [...document.images].map(i => ({src: i.getAttribute('src'), natural: i.naturalWidth,
      shown: i.getBoundingClientRect().width,
      drawn: parseFloat(i.style.width) || parseFloat(i.getAttribute('width')) || null,
      output: !!i.closest('.cell_output')}));
  const cells = [...art.querySelectorAll('td, th')].map(c => c.innerText);
  // the number as shown: a hidden one (display: none) is no number, though innerText would still read it
  const number = (el, sel) => { const n = el.querySelector(sel);
      return n && n.getClientRects().length ? n.innerText.trim() : null; };
  const tables = [...art.querySelectorAll('table')].map(t => number(t, 'caption .caption-number'));
  const figures = [...art.querySelectorAll('figure')].map(f => number(f, 'figcaption .caption-number'));
  // (texts are cut by whole characters: half a surrogate pair, as in a math letter, breaks WebDriver)
  // every screen: the page's own sideways scroll, the captions once scrolled to, the tables' reach
  const view = document.documentElement.clientWidth;
  const clippers = el => { const out = []; for (let p = el.parentElement; p; p = p.parentElement) {
      if (getComputedStyle(p).overflowX !== 'visible') out.push(p); } return out; };
  const captions = [];
  for (const c of art.querySelectorAll('table > caption')) {
    c.scrollIntoView({block: 'center'});
    const b = c.getBoundingClientRect();
    const clipped = clippers(c).some(p => { const r = p.getBoundingClientRect();
        return b.left < r.left - 1 || b.right > r.right + 1; });
    captions.push({text: [...c.innerText.trim().replace(/\s+/g, ' ')].slice(0, 50).join(''),
                   left: b.left, right: b.right, width: b.width, clipped});
  }
  const unreachable = [];
  for (const t of art.querySelectorAll('table')) {
    const b = t.getBoundingClientRect();
    if (b.right <= view + 1 && b.left >= -1) continue;
    const box = clippers(t).find(p => ['auto', 'scroll'].includes(getComputedStyle(p).overflowX) &&
        p.scrollWidth > p.clientWidth);
    const r = box && box.getBoundingClientRect();
    if (!box || r.left < -1 || r.right > view + 1) unreachable.push(describe(t));
  }
  window.scrollTo(0, 0);
  const captionOf = img => { const f = img.closest('figure'); const c = f && f.querySelector('figcaption');
      if (!c) return null; const copy = c.cloneNode(true);
      copy.querySelectorAll('.caption-number, a.headerlink').forEach(n => n.remove());
      return copy.textContent.trim(); };
  const alts = [...document.images].map(i => ({src: i.getAttribute('src'), alt: i.getAttribute('alt'),
      caption: captionOf(i)}));
  const sidebar = [...document.querySelectorAll('.bd-sidebar-primary a, .prev-next-area a, .bd-breadcrumbs')]
      .map(a => a.textContent.trim()).filter(t => /\\/.test(t));
  done({column: right - left, figureWidth, wide, images, cells, tables, figures,
        view, scrollWidth: document.documentElement.scrollWidth, captions, unreachable, alts,
        title: document.title, sidebarTex: sidebar,
        mathNodes: document.querySelectorAll('span.math, div.math').length,
        mathRendered: document.querySelectorAll('mjx-container').length,
        mathErrors: document.querySelectorAll('mjx-merror').length,
        text: art.innerText});
};
settle().catch(e => done({error: String(e)}));
"""


def _chromium():
    browser, driver = shutil.which("chromium"), shutil.which("chromedriver")
    if browser and driver:
        return browser, driver
    message = ("Chromium is not installed, so the browser test cannot run: install Debian's chromium and "
               "chromium-driver (apt-get install chromium chromium-driver, as root; .ci/run does it)")
    if os.environ.get("CI") == "true":
        pytest.fail(message + ". CI must run the browser test.")
    pytest.skip(message)


@pytest.fixture(scope="module")
def html_dir(tmp_path_factory) -> Path:
    given = os.environ.get("BOOK_HTML")
    if given:
        path = Path(given)
        if not path.is_absolute():
            path = ROOT / path
        assert (path / "index.html").is_file(), f"BOOK_HTML={given} holds no built book (make html)"
        return path
    assert (ROOT / "_vendor" / "mathjax" / "tex-chtml.js").is_file(), \
        "the book's MathJax is missing: run `make mathjax` (or `make html`) first"
    out = tmp_path_factory.mktemp("book")
    proc = subprocess.run([str(Path(sys.executable).with_name("jupyter-book")), "build", str(ROOT),
                           "--path-output", str(out), "-W", "-n", "--keep-going"],
                          capture_output=True, text=True, timeout=900)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-3000:]
    return out / "_build" / "html"


def _pages(html_dir: Path) -> list[str]:
    pages = []
    for path in sorted(html_dir.rglob("*.html")):
        rel = path.relative_to(html_dir).as_posix()
        if rel in SKIPPED_PAGES or rel.split("/")[0] in ("_static", "_sources", "_images"):
            continue
        pages.append(rel)
    return pages


def _content_checked(page: str) -> bool:
    if os.environ.get("FRICTIONLIB_BROWSER_ALL") == "1":
        return True
    return page in ("intro.html", API_PAGE) or Path(page).stem == "scorecard" or \
        any(page == f"chapters/{name}.html" for name in CONVERTED)


def _collect(html_dir: Path, width: int) -> dict[str, dict]:
    """What Chromium shows on every page in a window ``width`` CSS px wide: page -> collected facts.
    The width is set by device-metrics emulation (a headless window cannot be narrower than 500 px)."""
    browser, driver_path = _chromium()
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    results = {}
    with tempfile.TemporaryDirectory() as profile:
        options = webdriver.ChromeOptions()
        options.binary_location = browser
        for flag in CHROMIUM_FLAGS + [f"--user-data-dir={profile}"]:
            options.add_argument(flag)
        driver = webdriver.Chrome(service=Service(driver_path), options=options)
        try:
            driver.set_script_timeout(60)
            if width != 1280:
                driver.execute_cdp_cmd("Emulation.setDeviceMetricsOverride",
                                       {"width": width, "height": 844, "deviceScaleFactor": 1, "mobile": False})
            for page in _pages(html_dir):
                driver.get((html_dir / page).as_uri())
                results[page] = driver.execute_async_script(COLLECT_JS)
                assert "error" not in results[page], f"{page}: {results[page]['error']}"
                assert results[page]["view"] <= width, f"{page}: the window is {results[page]['view']} px wide"
        finally:
            driver.quit()
    return results


@pytest.fixture(scope="module")
def seen(html_dir) -> dict[str, dict]:
    """What Chromium shows on every page at 1280 px: page (relative path) -> collected facts."""
    return _collect(html_dir, 1280)


@pytest.fixture(scope="module")
def narrow(html_dir) -> dict[str, dict]:
    """The same at a phone's 390 px."""
    return _collect(html_dir, WIDTHS[1])


@pytest.fixture(params=WIDTHS, ids=lambda w: f"{w}px")
def screen(request) -> dict[str, dict]:
    """Every page's facts at each width of :data:`WIDTHS`."""
    return request.getfixturevalue("seen" if request.param == WIDTHS[0] else "narrow")


def _report(problems: dict[str, list[str]]) -> str:
    return "\n".join(f"{page}:\n  " + "\n  ".join(found) for page, found in problems.items() if found)


def _assert_every_page(seen, check, content: bool = False) -> None:
    """``check(facts) -> problems`` on every page (``content``: on the content-checked pages)."""
    problems = {page: check(s) for page, s in seen.items() if not content or _content_checked(page)}
    assert not any(problems.values()), _report(problems)


def test_the_book_has_its_pages(html_dir, seen):
    assert 'url=intro.html' in (html_dir / "index.html").read_text()
    assert "intro.html" in seen
    assert API_PAGE in seen, "the API reference page is missing (api.md in _toc.yml)"
    for name in CONVERTED:
        assert f"chapters/{name}.html" in seen


def _math(s) -> list[str]:
    found = []
    if s["mathRendered"] < s["mathNodes"]:
        found.append(f"{s['mathNodes']} math elements, {s['mathRendered']} rendered by MathJax")
    if s["mathErrors"]:
        found.append(f"{s['mathErrors']} MathJax errors")
    raw = RAW_TEX.findall(s["text"])
    if raw:
        found.append(f"raw TeX delimiters in the visible text: {raw[:5]}")
    return found


def test_math_is_rendered_by_the_books_own_mathjax(seen):
    _assert_every_page(seen, _math)


def test_every_image_loads(seen):
    _assert_every_page(seen, lambda s: [f"{i['src']} did not load" for i in s["images"] if i["natural"] == 0])


def test_nothing_is_wider_than_the_text_column(seen):
    _assert_every_page(seen, lambda s: s["wide"], content=True)


def _machinery(s, page: str) -> list[str]:
    found = [f"fingerprint text visible: {len(FINGERPRINT.findall(s['text']))} times"] \
        if FINGERPRINT.search(s["text"]) else []
    if GLUE_CHECK.search(s["text"]):
        found.append("glue check lines visible (tag the cell remove-stdout)")
    if re.search(r"\bNaN\b", s["text"]) and page != API_PAGE:  # the API page documents NaN results
        found.append("NaN visible")
    cut = [c for c in s["cells"] if "..." in c or "…" in c]
    if cut:
        found.append(f"table cells cut with '...': {cut[:3]}")
    return found


def test_no_machinery_in_sight(seen):
    problems = {page: _machinery(s, page) for page, s in seen.items() if _content_checked(page)}
    assert not any(problems.values()), _report(problems)


def _numbers(s) -> list[str]:
    return [f"a table without a number ({n!r})" for n in s["tables"]
            if not (n and re.match(r"^Table \d+\.\d+", n))] + \
        [f"a figure without a number ({n!r})" for n in s["figures"]
         if not (n and re.match(r"^Figure \d+\.\d+", n))]


def _unnumbered(s) -> list[str]:
    return [f"a table shows the number {n!r} (a page outside the numbered chapters: it would read as "
            "the paper's; display.table(..., numbered=False))" for n in s["tables"] if n] + \
        [f"a figure on a page outside the numbered chapters ({n!r})" for n in s["figures"]]


def _outside_the_chapters(page: str) -> bool:
    """The landing page, the scorecard and the API page, outside the numbered chapters: Sphinx would number a
    table there 1, 2, ..., which reads as the paper's."""
    return page in ("intro.html", API_PAGE) or Path(page).stem == "scorecard"


def test_every_table_and_figure_is_numbered_per_chapter(seen):
    problems = {page: (_unnumbered(s) if _outside_the_chapters(page) else _numbers(s))
                for page, s in seen.items() if _content_checked(page)}
    assert not any(problems.values()), _report(problems)


def _figure_sizes(s) -> list[str]:
    found = []
    for i in (i for i in s["images"] if i["output"]):
        if i["drawn"] is None or abs(i["shown"] - float(i["drawn"])) > 1:
            found.append(f"{i['src']} drawn {i['drawn']} px wide, shown {i['shown']:.0f} px "
                         "(make it with frictionlib.book.style.figure)")
        elif i["natural"] < 2 * i["shown"] - 2:
            found.append(f"{i['src']} stored {i['natural']} px for {i['shown']:.0f} px shown (not 2x)")
    return found


def test_figures_are_shown_at_their_drawn_size_and_stored_sharp(seen):
    _assert_every_page(seen, _figure_sizes, content=True)


def test_the_column_is_as_wide_as_the_figure_style_assumes(seen):
    for page, s in seen.items():
        assert abs(s["column"] - style.COLUMN_WIDTH_PX) <= 1, \
            f"{page}: text column {s['column']} px, frictionlib.book.style says {style.COLUMN_WIDTH_PX}"
        if s["figureWidth"] is not None:
            assert abs(s["figureWidth"] - style.FIGURE_WIDTH_PX) <= 1, \
                f"{page}: figure column {s['figureWidth']} px, the style says {style.FIGURE_WIDTH_PX}"


def _links(html_dir: Path, page: str):
    """(tag, url) of every link and asset of a page."""
    from bs4 import BeautifulSoup

    soup = BeautifulSoup((html_dir / page).read_text(), "html.parser")
    for tag, attr in (("a", "href"), ("img", "src"), ("script", "src"), ("link", "href")):
        for el in soup.find_all(tag):
            if el.get(attr):
                yield tag, el[attr]


def _ids(html_dir: Path, page: str, cache: dict) -> set[str]:
    if page not in cache:
        from bs4 import BeautifulSoup

        soup = BeautifulSoup((html_dir / page).read_text(), "html.parser")
        cache[page] = {el["id"] for el in soup.find_all(id=True)} | \
            {el["name"] for el in soup.find_all("a", attrs={"name": True})}
    return cache[page]


def _broken_links(html_dir: Path, page: str, cache: dict) -> list[str]:
    broken = []
    for tag, url in _links(html_dir, page):
        parts = urlsplit(url)
        if parts.scheme in ("http", "https") or url.startswith("//"):
            if tag != "a":
                broken.append(f"<{tag}> fetched from the network: {url}")
            continue
        if parts.scheme in ("mailto", "javascript", "data"):
            continue
        target = (html_dir / page).parent / unquote(parts.path) if parts.path else html_dir / page
        target = target.resolve()
        if not target.exists():
            broken.append(f"<{tag}> {url}: no such file")
        elif tag == "a" and parts.fragment and target.suffix == ".html":
            rel = target.relative_to(html_dir.resolve()).as_posix()
            if unquote(parts.fragment) not in _ids(html_dir, rel, cache):
                broken.append(f"<a> {url}: no anchor #{parts.fragment} in {rel}")
    return broken


def test_every_internal_link_resolves_and_nothing_comes_from_the_network(html_dir, seen):
    cache: dict = {}
    problems = {page: _broken_links(html_dir, page, cache) for page in seen}
    assert not any(problems.values()), _report(problems)
    # the scorecard (when the book has one) is a page of links to the evidence: it must have them
    for page in (p for p in seen if Path(p).stem == "scorecard"):
        internal = [url for tag, url in _links(html_dir, page)
                    if tag == "a" and not urlsplit(url).scheme and not url.startswith("#")
                    and "_static" not in url and "genindex" not in url and "search" not in url]
        assert internal, f"{page} links to no section of the book"


def _sideways(s) -> list[str]:
    return [f"the page scrolls sideways: {s['scrollWidth']} px wide in a {s['view']} px window"] \
        if s["scrollWidth"] > s["view"] else []


def test_no_page_scrolls_sideways(screen):
    _assert_every_page(screen, _sideways)


def _captions(s) -> list[str]:
    found = [f"caption {c['text']!r} at {c['left']:.0f}-{c['right']:.0f} px, the window is {s['view']} px"
             for c in s["captions"] if c["width"] == 0 or c["left"] < -1 or c["right"] > s["view"] + 1]
    found += [f"caption {c['text']!r} is cut by the box around it" for c in s["captions"] if c["clipped"]]
    return found + [f"{t} runs past the window in no box that scrolls to it" for t in s["unreachable"]]


def test_every_table_caption_is_in_view_and_every_column_within_reach(screen):
    _assert_every_page(screen, _captions)


def _titles(s) -> list[str]:
    found = [f"page title with TeX: {s['title']!r}"] if "\\" in s["title"] else []
    return found + [f"sidebar or navigation text with TeX: {t!r}" for t in s["sidebarTex"]]


def test_page_titles_and_the_sidebar_show_no_tex(screen, html_dir):
    _assert_every_page(screen, _titles)
    from bs4 import BeautifulSoup

    for page in screen:  # the source too: the sidebar of a page is its neighbours' titles, typeset or not
        soup = BeautifulSoup((html_dir / page).read_text(), "html.parser")
        nav = soup.select_one(".bd-sidebar-primary")
        assert "\\" not in soup.title.get_text() and (nav is None or "\\(" not in nav.get_text()), page


#: an alt text that is a file's name or a hash, not a description
FILE_LIKE = re.compile(r"[0-9a-f]{16,}|\.(png|jpe?g|svg|gif)$", re.I)


def _words(text: str) -> set[str]:
    return {w.lower() for w in re.findall(r"[A-Za-z]{4,}", text or "")}


def alt_problems(images: list[dict]) -> list[str]:
    """Images whose alt text is missing, a file name or hash, or not taken from their figure's caption
    (``images``: ``{src, alt, caption}``, caption None outside a figure)."""
    found = []
    for i in images:
        alt = (i["alt"] or "").strip()
        if not alt or FILE_LIKE.search(alt):
            found.append(f"{i['src']}: alt text {alt!r} (a file name or hash, or none)")
        elif i["caption"] is not None:
            words, caption = _words(alt), _words(i["caption"])
            if len(words) < 3 or len(words & caption) < 0.8 * len(words):
                found.append(f"{i['src']}: alt text {alt[:60]!r} is not its caption {i['caption'][:60]!r}")
    return found


def test_every_image_has_its_caption_as_alt_text(screen):
    _assert_every_page(screen, lambda s: alt_problems(s["alts"]))


def test_the_alt_text_check_sees_a_hash_and_a_foreign_text():
    caption = "The width sweep: RMS and maximum error against the layer"
    assert alt_problems([{"src": "a.png", "alt": "The width sweep: RMS and maximum error against the layer",
                          "caption": caption}]) == []
    assert alt_problems([{"src": "a.png", "alt": "../_images/e492fb633ac3a275c0881125c1527290.png",
                          "caption": caption}])
    assert alt_problems([{"src": "a.png", "alt": "", "caption": None}])
    assert alt_problems([{"src": "a.png", "alt": "Chattering against the tracking error", "caption": caption}])


def test_the_paper_map_sends_each_figure_to_the_chapter_that_redoes_it(html_dir):
    """The landing page's map: the section a row names and the figure or table it cites are on one page."""
    from bs4 import BeautifulSoup

    soup = BeautifulSoup((html_dir / "intro.html").read_text(), "html.parser")
    table = soup.find("table", id="tab-paper-map")
    assert table is not None, "intro.html has no table tab-paper-map"
    for row in table.find_all("tr")[1:]:
        cells = row.find_all("td")
        first = lambda cell: next((a["href"].split("#")[0] for a in cell.find_all("a", href=True)), None)  # noqa: E731
        section, redone = first(cells[2]), first(cells[3])
        if section and redone:
            assert section == redone, f"{cells[0].get_text()}: section on {section}, figure on {redone}"
