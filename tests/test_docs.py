"""The documentation site: every public name documented and in the API reference, no broken internal link or
image, and what a newcomer looks for within two clicks of the front page, in a real browser.

The site is the one ``.ci/run`` builds (``sphinx-build -W``, gallery in its quick mode) when ``RRS_DOCS_BUILT``
names it; otherwise this module builds it once into a temporary folder. The browser test drives headless
Chromium through selenium; where Chromium or its driver cannot be had it is skipped with the reason, unless
``RRS_REQUIRE_BROWSER=1`` (what ``.ci/run`` sets), which makes that a failure.
"""

import functools
import http.server
import os
import shutil
import subprocess
import sys
import threading
import urllib.parse
import urllib.request
from html.parser import HTMLParser
from pathlib import Path

import pytest

import estimation
import plant
import rhc

ROOT = Path(__file__).resolve().parents[1]
PACKAGES = (rhc, estimation, plant)


@pytest.fixture(scope="module")
def site(tmp_path_factory) -> Path:
    built = os.environ.get("RRS_DOCS_BUILT")
    if built:
        return Path(built)
    out = tmp_path_factory.mktemp("site")
    env = {**os.environ, "RRS_DOCS_QUICK": "1"}
    subprocess.run([sys.executable, "-m", "sphinx", "-W", "-q", "-b", "html", str(ROOT / "docs"), str(out)],
                   check=True, env=env, cwd=ROOT)
    return out


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []
        self.images: list[str] = []
        self.ids: set[str] = set()
        self.rows: list[list[str]] = []
        self._cell: list[str] | None = None

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "a" and a.get("href"):
            self.links.append(a["href"])
        if tag == "img" and a.get("src"):
            self.images.append(a["src"])
        if tag == "tr":
            self.rows.append([])
        if tag == "td":
            self._cell = []

    def handle_endtag(self, tag):
        if tag == "td" and self._cell is not None and self.rows:
            self.rows[-1].append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data):
        if self._cell is not None:
            self._cell.append(data)


@functools.cache
def _parse(path: Path) -> _Links:
    p = _Links()
    p.feed(path.read_text(encoding="utf-8"))
    return p


def test_every_public_name_has_a_docstring_and_a_summary_in_the_api_reference(site):
    api = _parse(site / "api.html")
    # The autosummary table's first cell is the name with its signature, the second its summary line.
    rows = {r[0].split("(")[0].strip(): r[1] for r in api.rows if len(r) >= 2}
    for pkg in PACKAGES:
        for name in pkg.__all__:
            obj, full = getattr(pkg, name), f"{pkg.__name__}.{name}"
            if callable(obj):
                assert (obj.__doc__ or "").strip(), f"{full} has no docstring"
                assert rows.get(name, "").strip(), f"{full} has no summary in the API reference"
                assert (site / "generated" / f"{full}.html").exists(), f"no page for {full}"
            else:  # a constant: described on the API page itself
                assert full in api.ids, f"{full} is not in the API reference"


def test_no_internal_link_or_image_is_broken(site):
    pages = sorted(site.rglob("*.html"))
    assert len(pages) > 20
    for page in pages:
        parsed = _parse(page)
        for ref in parsed.links + parsed.images:
            url = urllib.parse.urlparse(ref)
            if url.scheme or ref.startswith("//") or ref.startswith("mailto:"):
                continue
            target = page if not url.path else (page.parent / urllib.parse.unquote(url.path)).resolve()
            assert target.exists(), f"{page.relative_to(site)}: broken link {ref}"
            if url.fragment and target.suffix == ".html":
                assert url.fragment in _parse(target).ids, f"{page.relative_to(site)}: no anchor {ref}"


# What a newcomer looks for first, and a text that says it is there.
GOALS = {
    "the install commands": "pip install . && rrs",
    "the loop snippet": "delta = ctrl.step(y, psi_ref=0.0)",
    "the option that bounds the heading": "--heading-limit",
    "the roll result beside its bound": "clairvoyant bound",
    "how to run a study on a Dask cluster": "--scheduler tls://",
}


def _browser():
    try:
        from selenium import webdriver
        from selenium.common.exceptions import WebDriverException
    except ImportError as exc:
        return None, f"selenium is not installed ({exc})"
    chromium = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if not (chromium and driver):
        return None, "Debian's chromium and chromium-driver are not installed"
    options = webdriver.ChromeOptions()
    options.binary_location = chromium
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"):
        options.add_argument(arg)
    try:
        from selenium.webdriver.chrome.service import Service

        return webdriver.Chrome(service=Service(driver), options=options), ""
    except WebDriverException as exc:
        return None, f"Chromium would not start: {exc.msg}"


def test_a_reader_finds_each_goal_within_two_clicks_in_chromium(site):
    browser, reason = _browser()
    if browser is None:
        if os.environ.get("RRS_REQUIRE_BROWSER") == "1":
            pytest.fail(f"the browser test must run here: {reason}")
        pytest.skip(reason)
    from selenium.webdriver.support.ui import WebDriverWait

    handler = functools.partial(http.server.SimpleHTTPRequestHandler, directory=str(site))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{server.server_address[1]}/"
    found: dict[str, str] = {}
    try:
        frontier, seen, fetched = [base + "index.html"], set(), set()
        for clicks in range(3):  # the front page, then one and two clicks from it
            following = []
            for url in frontier:
                page = url.split("#")[0]
                if page in seen:
                    continue
                seen.add(page)
                browser.get(page)
                # On a loaded machine the document may not be there yet when get() returns.
                body = WebDriverWait(browser, 60).until(lambda b: b.find_elements("tag name", "body"))[0]
                text = body.get_attribute("textContent")
                for goal, needle in GOALS.items():
                    if goal not in found and needle in text:
                        found[goal] = f"{page} ({clicks} click(s))"
                broken = browser.execute_script(
                    "return Array.from(document.images).filter(i => !(i.complete && i.naturalWidth > 0))"
                    ".map(i => i.src)")
                assert not broken, f"{page}: images that did not load: {broken}"
                for href in browser.execute_script("return Array.from(document.links).map(a => a.href)"):
                    target = href.split("#")[0]
                    if not href.startswith(base) or target in fetched:
                        continue
                    fetched.add(target)
                    with urllib.request.urlopen(target) as resp:
                        assert resp.status == 200, f"{page}: broken link {href}"
                    following.append(href)
            frontier = following
    finally:
        browser.quit()
        server.shutdown()
    missing = sorted(set(GOALS) - set(found))
    assert not missing, f"not within two clicks of the front page: {missing}; found {found}"
