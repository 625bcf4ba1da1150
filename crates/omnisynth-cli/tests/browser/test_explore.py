"""`omnisynth explore` in a real browser: Debian's headless Chromium driven by
Playwright (launched with the system browser; Playwright's own browser
download is never used).

Run by ci.sh, which starts `omnisynth explore --port 0` and passes its URL in
EXPLORE_URL. Checks: the page loads without console errors; the heading
slider changes the map slice (to the one /api/map serves); a click on the
map draws a path whose displayed time is the /api/solve time for that goal;
the animation ends at the goal pose. The page's load time and the time from
click to drawn path are measured and printed; a screenshot is kept in
EXPLORE_ARTEFACTS (default target/explore-test).

With CI set, a missing Chromium or Playwright fails the run instead of
skipping it.
"""

import json
import math
import os
import pathlib
import shutil
import time
import urllib.parse
import urllib.request

import pytest

CHROMIUM = os.environ.get("EXPLORE_CHROMIUM", "/usr/bin/chromium")
CHROMIUM_ARGS = [
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
ROOT = pathlib.Path(__file__).resolve().parents[4]
ARTEFACTS = pathlib.Path(os.environ.get("EXPLORE_ARTEFACTS", ROOT / "target" / "explore-test"))
# Generous: the CI machine has 2 shared cores.
TIMEOUT_MS = 30_000
VIEWPORT = {"width": 1280, "height": 900}
# Canvas points (CSS pixels from the map's top-left) clicked in the tests: a
# goal up and to the right of the start, and one for the screenshot.
CLICK = (470, 215)
# Slider steps (1° each) the slice test moves the goal heading by.
SLIDER_STEPS = 30


def require(condition, reason):
    """Skip when something the test needs is missing, but fail under CI."""
    if condition:
        return
    if os.environ.get("CI"):
        pytest.fail(f"{reason} (CI is set: the browser test must run)")
    pytest.skip(reason)


try:
    from playwright.sync_api import sync_playwright
except ImportError:  # pragma: no cover - exercised where playwright is absent
    sync_playwright = None

TIMINGS = {}


def api(path, base=None, **params):
    """GET an API path of the running server (or of `base`) and parse its JSON."""
    url = (base or os.environ["EXPLORE_URL"]).rstrip("/") + path
    if params:
        url += "?" + urllib.parse.urlencode({k: repr(v) if isinstance(v, float) else v for k, v in params.items()})
    with urllib.request.urlopen(url, timeout=30) as r:
        assert r.status == 200
        return json.load(r)


@pytest.fixture(scope="module")
def browser():
    require(sync_playwright is not None, "Playwright for Python is not installed")
    require(shutil.which(CHROMIUM) or os.path.exists(CHROMIUM), f"no Chromium at {CHROMIUM}")
    require(os.environ.get("EXPLORE_URL"), "EXPLORE_URL is not set (run tests/browser/ci.sh)")
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    with sync_playwright() as p:
        b = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS)
        yield b
        b.close()
    print_timings()


def open_page(browser, url):
    """A new page at `url`, recording console errors and warnings, page
    errors and failed requests in `page.problems`, once its first map is drawn."""
    pg = browser.new_page(viewport=VIEWPORT)
    pg.set_default_timeout(TIMEOUT_MS)
    pg.problems = []
    pg.on("console", lambda m: m.type in ("error", "warning") and pg.problems.append(f"console {m.type}: {m.text}"))
    pg.on("pageerror", lambda e: pg.problems.append(f"page error: {e}"))
    pg.on("requestfailed", lambda r: pg.problems.append(f"request failed: {r.url} {r.failure}"))
    start = time.perf_counter()
    pg.goto(url)
    pg.wait_for_selector("body[data-ready='1']")
    pg.load_ms = (time.perf_counter() - start) * 1000
    return pg


@pytest.fixture(scope="module")
def page(browser):
    pg = open_page(browser, os.environ["EXPLORE_URL"])
    TIMINGS["load_wall_ms"] = pg.load_ms
    yield pg
    pg.close()


def print_timings():
    ARTEFACTS.mkdir(parents=True, exist_ok=True)
    (ARTEFACTS / "timings.json").write_text(json.dumps(TIMINGS, indent=2) + "\n")
    print()
    for k, v in TIMINGS.items():
        print(f"explore timing  {k:<28} {v:8.1f} ms")


def overlay_box(page):
    page.evaluate("window.scrollTo(0, 0)")
    box = page.locator("#overlay").bounding_box()
    assert box and box["width"] > 100, box
    return box


def map_point(page, px, py):
    """The world goal the page computes for canvas point (px, py): the map's transform."""
    m = page.evaluate("window.explore.map()")
    s = (m["x"][1] - m["x"][0]) / overlay_box(page)["width"]
    return m["x"][0] + px * s, m["y"][1] - py * s


def test_page_loads_without_errors(page):
    assert page.title() == "omnisynth explore"
    info = api("/api/info")
    assert page.locator("#layout").inner_text() == info["layout"]
    assert info["layout"] == "kiwi"
    nav = page.evaluate(
        "(() => { const n = performance.getEntriesByType('navigation')[0];"
        " return {dcl: n.domContentLoadedEventEnd, load: n.loadEventEnd}; })()"
    )
    TIMINGS["dom_content_loaded_ms"] = nav["dcl"]
    TIMINGS["load_event_ms"] = nav["load"]
    TIMINGS["map_drawn_ms"] = page.evaluate("window.explore.timings.mapReady")
    # The first map is the default slice, as /api/map serves it.
    m = page.evaluate("window.explore.map()")
    want = api("/api/map", theta=0.0, size=info["map_defaults"]["size"])
    assert m["family"] == want["family"]
    assert m["time"] == want["time"]
    assert page.problems == []


def test_slider_changes_the_slice(page):
    canvas = page.locator("#map")
    before = canvas.evaluate("c => c.toDataURL()")
    version = int(canvas.get_attribute("data-version"))
    slider = page.locator("#theta")
    slider.focus()
    for _ in range(SLIDER_STEPS):
        page.keyboard.press("ArrowRight")
    theta = float(slider.input_value())
    assert theta == pytest.approx(math.radians(SLIDER_STEPS), abs=1e-9)
    # Requests are coalesced: wait for the map of the slider's final value.
    page.wait_for_function(
        "t => { const c = document.getElementById('map');"
        " return Number(c.dataset.theta) === t && !window.explore.state.mapBusy; }",
        arg=theta,
    )
    assert int(canvas.get_attribute("data-version")) > version
    assert canvas.evaluate("c => c.toDataURL()") != before
    m = page.evaluate("window.explore.map()")
    want = api("/api/map", theta=theta, size=m["size"])
    assert m["theta"] == theta
    assert m["family"] == want["family"] and m["time"] == want["time"]
    old = api("/api/map", theta=0.0, size=m["size"])
    assert m["family"] != old["family"] or m["time"] != old["time"]
    assert page.problems == []


def test_click_draws_the_optimal_path(page):
    box = overlay_box(page)
    before = int(page.evaluate("document.body.dataset.path || '0'"))
    start = time.perf_counter()
    page.mouse.click(box["x"] + CLICK[0], box["y"] + CLICK[1])
    page.wait_for_function("n => Number(document.body.dataset.path || 0) > n", arg=before)
    TIMINGS["click_to_path_wall_ms"] = (time.perf_counter() - start) * 1000
    TIMINGS["click_to_path_page_ms"] = page.evaluate("window.explore.timings.clickToPath")

    goal = [float(page.locator(s).input_value()) for s in ("#gx", "#gy", "#gtheta")]
    x, y = map_point(page, *CLICK)
    pixel = (page.evaluate("window.explore.map()")["x"][1] * 2) / box["width"]
    assert abs(goal[0] - x) <= pixel and abs(goal[1] - y) <= pixel, (goal, x, y)
    assert goal[2] == float(page.locator("#theta").input_value())

    sol = api("/api/solve", x=goal[0], y=goal[1], theta=goal[2])
    shown = page.locator("#path-time")
    assert float(shown.get_attribute("data-time")) == sol["time"]
    assert shown.inner_text() == f"{sol['time']:.9f}"
    assert page.locator("#path-family").inner_text() == sol["family"]
    assert page.locator("#path-structure").inner_text() == sol["structure"]
    assert page.locator("#segments tbody tr").count() == len(sol["segments"])
    # The path is on the overlay, in the colours of its segments' kinds.
    kinds = {k["name"]: k["colour"] for k in api("/api/info")["kinds"]}
    drawn = sorted({s["kind"] for s in sol["segments"]} - {"spin"})
    # One read of the overlay (more would make Chromium warn about readbacks).
    counts = page.evaluate(
        """hexes => { const c = document.getElementById('overlay');
             const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
             return hexes.map(hex => {
               const v = parseInt(hex.slice(1), 16), r = v >> 16, g = (v >> 8) & 255, b = v & 255;
               let n = 0;
               for (let k = 0; k < d.length; k += 4)
                 if (d[k + 3] === 255 && Math.abs(d[k] - r) < 3 && Math.abs(d[k + 1] - g) < 3
                     && Math.abs(d[k + 2] - b) < 3) n++;
               return n; }); }""",
        [kinds[k] for k in drawn],
    )
    assert drawn and all(n > 20 for n in counts), (drawn, counts)
    page.solution = sol
    assert page.problems == []


def test_animation_reaches_the_goal(page):
    sol = page.solution
    page.locator("#speed").select_option("4")
    page.locator("#play").click()
    page.wait_for_selector("#play[data-state='ended']", timeout=TIMEOUT_MS + 1000 * sol["time"] / 4)
    pose = page.locator("#robot-pose")
    at = [float(pose.get_attribute(f"data-{k}")) for k in ("x", "y", "theta")]
    assert float(pose.get_attribute("data-t")) == sol["time"]
    # The animated robot ends exactly on the trajectory's end, which is the goal.
    assert at[:2] == sol["end"][:2]
    assert at[2] == pytest.approx(sol["end"][2], abs=1e-12)
    for k in range(3):
        assert at[k] == pytest.approx(sol["goal"][k], abs=1e-6)
    # Scrubbing half way puts the robot on the path, away from both ends.
    page.locator("#scrub").fill("450")
    mid = [float(pose.get_attribute(f"data-{k}")) for k in ("x", "y")]
    assert math.dist(mid, sol["goal"][:2]) > 0.1 and math.dist(mid, sol["start"][:2]) > 0.1
    # Hovering shows the goal, family and the exact time there.
    box = overlay_box(page)
    page.mouse.move(box["x"] + 200, box["y"] + 420)
    page.wait_for_function("() => document.getElementById('hover-time').textContent.includes('exact')")
    page.evaluate("window.scrollTo(0, 0)")
    page.screenshot(path=str(ARTEFACTS / "screenshot.png"))
    assert (ARTEFACTS / "screenshot.png").stat().st_size > 10_000
    assert page.problems == []


def test_typed_goal_from_an_edited_start(page):
    page.evaluate("window.scrollTo(0, 0)")
    for sel, v in (("#x0", "1"), ("#y0", "-0.5"), ("#theta0", "0.3")):
        page.locator(sel).fill(v)
    page.locator("#start-form button").click()
    page.wait_for_function(
        "() => { const m = window.explore.map(); return m.start[0] === 1 && m.start[2] === 0.3"
        " && !window.explore.state.mapBusy; }"
    )
    before = int(page.evaluate("document.body.dataset.path || '0'"))
    for sel, v in (("#gx", "-2"), ("#gy", "3"), ("#gtheta", "1")):
        page.locator(sel).fill(v)
    page.locator("#solve").click()
    page.wait_for_function("n => Number(document.body.dataset.path || 0) > n", arg=before)
    sol = api("/api/solve", x=-2.0, y=3.0, theta=1.0, x0=1.0, y0=-0.5, theta0=0.3)
    assert float(page.locator("#path-time").get_attribute("data-time")) == sol["time"]
    # The map slice follows the typed goal's heading, around the new start.
    page.wait_for_function("() => Number(document.getElementById('map').dataset.theta) === 1"
                           " && !window.explore.state.mapBusy")
    assert float(page.locator("#theta").input_value()) == pytest.approx(1.0, abs=0.01)
    m = page.evaluate("window.explore.map()")
    assert m["start"] == [1.0, -0.5, 0.3] and m["theta"] == 1.0
    assert page.problems == []


def test_physical_units(browser):
    """A server started with --wheel-distance 0.2 --rim-speed 0.5 (ci.sh's
    second one): metres and seconds by default, model units on request."""
    url = os.environ.get("EXPLORE_URL_SI")
    require(url, "EXPLORE_URL_SI is not set (run tests/browser/ci.sh)")
    pg = open_page(browser, url)
    assert "L = 0.2 m" in pg.locator("#units-text").inner_text()
    assert float(pg.locator("#extent").input_value()) == pytest.approx(12 * 0.2)
    box = overlay_box(pg)
    before = int(pg.evaluate("document.body.dataset.path || '0'"))
    pg.mouse.click(box["x"] + CLICK[0], box["y"] + CLICK[1])
    pg.wait_for_function("n => Number(document.body.dataset.path || 0) > n", arg=before)
    goal = [float(pg.locator(s).input_value()) for s in ("#gx", "#gy", "#gtheta")]
    sol = api("/api/solve", base=url, x=goal[0], y=goal[1], theta=goal[2])
    assert sol["units"] == "SI"
    assert pg.locator("#path-time").inner_text() == f"{sol['time']:.9f} s"
    # In model units the same goal, scaled by L, takes the time scaled by V/L.
    pg.locator("#units").select_option("model")
    pg.wait_for_function("() => window.explore.map().units === 'model' && !window.explore.state.mapBusy")
    assert pg.locator("#result").is_hidden()
    model = api("/api/solve", base=url, x=goal[0] / 0.2, y=goal[1] / 0.2, theta=goal[2], units="model")
    assert model["time"] == pytest.approx(sol["time"] * 0.5 / 0.2, rel=1e-9)
    assert pg.problems == []
    pg.close()
