"""Interactive HTML replays (`run --html`): the embedded data is the episode's, exactly,
and the page works in a real headless browser (Debian's chromium, driven by selenium).

The browser tests need /usr/bin/chromium and /usr/bin/chromedriver, which `make test`
installs when it can (as root, with apt-get, unless PATHFOLLOW_NO_APT=1); where they are
missing the tests are skipped and say why.
"""

from __future__ import annotations

import base64
import contextlib
import csv
import io
import json
import os
import re
import time
from collections.abc import Iterator, Mapping
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from pathfollow.cli.main import main
from pathfollow.viz.replay import DATA_MARK

CHROMIUM = Path("/usr/bin/chromium")
CHROMEDRIVER = Path("/usr/bin/chromedriver")
SCREENSHOT = "PATHFOLLOW_REPLAY_SCREENSHOT"  # where the browser test saves its screenshot


def embedded(page: Path) -> dict[str, Any]:
    """The JSON object the page carries."""
    text = page.read_text(encoding="utf-8")
    start = text.index("const DATA = ") + len("const DATA = ")
    end = text.index(";\n", start)
    data: dict[str, Any] = json.loads(text[start:end].replace("<\\/", "</"))
    return data


def decode(b64: str, dtype: str) -> np.ndarray:
    return np.frombuffer(base64.b64decode(b64), dtype=dtype)


def trace_rows(path: Path) -> list[list[float]]:
    with path.open(newline="") as f:
        rows = list(csv.reader(f))
    return [[float(v) for v in row] for row in rows[1:]]


@pytest.fixture(scope="module")
def complex_replay(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    out = tmp_path_factory.mktemp("replay")
    page, trace = out / "complex.html", out / "complex.csv"
    assert main(["run", "complex", "--html", str(page), "--trace", str(trace)]) == 0
    return page, trace


def test_the_page_carries_the_trace_exactly(complex_replay: tuple[Path, Path]) -> None:
    page, trace = complex_replay
    assert DATA_MARK not in page.read_text(encoding="utf-8")
    data = embedded(page)
    rows = np.array(trace_rows(trace))
    assert data["steps"] == len(rows)
    player = decode(data["player"], "<f8").reshape(-1, 2)
    follower = decode(data["followers"][0], "<f8").reshape(-1, 2)
    states = decode(data["states"][0], "<f4").reshape(-1, 5)
    assert np.array_equal(player, rows[:, 1:3])
    assert np.array_equal(follower, rows[:, 3:5])
    assert np.array_equal(states, rows[:, 5:10].astype(np.float32))
    boids = decode(data["boids"], "<u2").reshape(-1, data["boid_count"], 2)
    assert boids.shape[0] == -(-data["steps"] // data["boid_every"])
    assert data["marks"]["reach"] == round(data["result"]["time_to_target"] / data["world"]["dt"])
    deepest = data["marks"]["worst_penetration"]
    assert rows[deepest, 9] == rows[:, 9].max()


def test_a_long_squad_episode_with_90_boids_stays_under_2_mb(tmp_path: Path) -> None:
    """60 s, 90 boids, a squad of four (the issue's bound), with the GIF beside it: the
    GIF must be the same with and without the replay."""
    from pathfollow.model.scenario import BUNDLED_DIR

    text = (BUNDLED_DIR / "moving.toml").read_text()
    text = text[: text.index("[vary]")].replace("count = 70", "count = 90")
    squad = "".join(
        f"[[followers]]\nposition = [{x}, {y}]\nmax_speed = 5.0\n\n"
        for x, y in ((6.0, 6.0), (8.0, 6.0), (6.0, 8.0), (8.0, 8.0))
    )
    text = text.replace("[follower]\nposition = [7.0, 7.0]\nmax_speed = 5.0\n", squad)
    world = tmp_path / "squad.toml"
    world.write_text(text)
    args = ["run", str(world), "--time-limit", "60", "--mode", "follow", "--fps", "5"]
    page, alone, both = tmp_path / "r.html", tmp_path / "alone.gif", tmp_path / "both.gif"
    assert main([*args, "--gif", str(alone)]) == 0
    assert main([*args, "--gif", str(both), "--html", str(page)]) == 0
    data = embedded(page)
    assert data["steps"] == 3601 and len(data["followers"]) == 4 and data["boid_count"] == 90
    assert page.stat().st_size < 2_000_000, page.stat().st_size
    assert alone.read_bytes() == both.read_bytes()


SQUAD = """
[scenario]
name = "squad5"
size = [30.0, 30.0]
time_limit = 10.0

[player]
position = [20.0, 20.0]

[flock]
count = 10

[[followers]]  # starts in its slot: reached at step 0
position = [22.0, 20.0]
offset = [2.0, 0.0]

[[followers]]
position = [4.0, 4.0]
offset = [-2.0, 0.0]
controller = "direct"

[[followers]]
position = [4.0, 9.0]
offset = [0.0, 2.0]

[[followers]]
position = [9.0, 4.0]
offset = [0.0, -2.0]
controller = "direct"

[[followers]]  # the fifth
position = [9.0, 9.0]
offset = [-2.0, -2.0]
"""


@pytest.fixture(scope="module")
def squad_replay(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, dict[str, Any]]:
    """A squad of five in an open world: its replay, its frames at scale 10, its result."""
    out = tmp_path_factory.mktemp("squad")
    world, page, frames = out / "squad5.toml", out / "squad.html", out / "frames"
    world.write_text(SQUAD)
    stdout = io.StringIO()
    with contextlib.redirect_stdout(stdout):
        args = ["run", str(world), "--html", str(page), "--frames", str(frames), "--scale", "10"]
        assert main([*args, "--json"]) == 0
    return page, frames, json.loads(stdout.getvalue())


def test_the_replay_draws_each_member_in_the_colour_of_the_pngs(
    squad_replay: tuple[Path, Path, dict[str, Any]],
) -> None:
    from PIL import Image

    from pathfollow.viz.palette import PALETTE, follower_ink

    page, frames, _ = squad_replay
    data = embedded(page)
    inks = [f["ink"] for f in data["world"]["followers"]]
    assert inks == ["#{:02x}{:02x}{:02x}".format(*PALETTE[follower_ink(i)]) for i in range(5)]
    assert len(set(inks)) == 5  # five members, five colours
    first = Image.open(frames / "frame_00000.png").convert("RGB")
    positions = decode(data["followers"][0], "<f8").reshape(-1, 2)[0:1].tolist()
    positions += [decode(f, "<f8").reshape(-1, 2)[0].tolist() for f in data["followers"][1:]]
    for i, (x, y) in enumerate(positions):
        r, g, b = first.getpixel((int(x * 10), int(300 - y * 10)))
        assert f"#{r:02x}{g:02x}{b:02x}" == inks[i], i  # the PNG's member i is that colour


def test_each_member_s_own_reach_is_marked(
    squad_replay: tuple[Path, Path, dict[str, Any]],
) -> None:
    page, _, result = squad_replay
    data = embedded(page)
    dt = data["world"]["dt"]
    times = [f["time_to_target"] for f in result["followers"]]
    assert data["marks"]["members"] == [round(t / dt) for t in times]
    assert data["marks"]["members"][0] == 0 and len(set(data["marks"]["members"])) == 5
    assert data["marks"]["reach"] == round(result["time_to_target"] / dt)
    names = [f["controller"] for f in data["world"]["followers"]]
    assert names == ["pf", "direct", "pf", "direct", "pf"]


def test_no_penetration_mark_when_nothing_touched(
    squad_replay: tuple[Path, Path, dict[str, Any]],
) -> None:
    page, _, result = squad_replay
    assert result["max_penetration"] == 0.0
    assert embedded(page)["marks"]["worst_penetration"] is None


# ---------------------------------------------------------------- in the browser


def no_browser_reason(missing: list[str], environ: Mapping[str, str]) -> str:
    """Why the browser tests skip: what is missing, and how `make test` would get it."""
    if environ.get("PATHFOLLOW_NO_APT", "0") not in ("", "0"):
        how = "PATHFOLLOW_NO_APT is set, so make test did not install them"
    else:
        how = "make test installs them as root with apt-get unless PATHFOLLOW_NO_APT=1"
    return (
        f"no {' or '.join(missing)}: the browser tests need Debian's chromium and "
        f"chromium-driver ({how})"
    )


def test_the_skip_reason_says_how_to_get_the_browser() -> None:
    missing = ["/usr/bin/chromium"]
    assert no_browser_reason(missing, {"PATHFOLLOW_NO_APT": "1"}) == (
        "no /usr/bin/chromium: the browser tests need Debian's chromium and chromium-driver "
        "(PATHFOLLOW_NO_APT is set, so make test did not install them)"
    )
    assert "unless PATHFOLLOW_NO_APT=1" in no_browser_reason(missing, {})


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    webdriver = pytest.importorskip("selenium.webdriver", reason="selenium is not installed")
    from selenium.webdriver.chrome.service import Service

    missing = [str(p) for p in (CHROMIUM, CHROMEDRIVER) if not p.exists()]
    if missing:
        pytest.skip(no_browser_reason(missing, os.environ))
    options = webdriver.ChromeOptions()
    for flag in (
        "--headless=new",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--disable-dev-shm-usage",
        "--window-size=1100,900",
    ):
        options.add_argument(flag)
    options.binary_location = str(CHROMIUM)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(str(CHROMEDRIVER)), options=options)
    try:
        yield driver
    finally:
        driver.quit()


INK_PIXELS = """
const c = document.getElementById('view'), g = c.getContext('2d');
const d = g.getImageData(0, 0, c.width, c.height).data, want = arguments[0];
let n = 0;
for (let i = 0; i < d.length; i += 4) {
  const hex = '#' + [d[i], d[i + 1], d[i + 2]].map(v => v.toString(16).padStart(2, '0')).join('');
  if (hex === want) n++;
}
return n;
"""


def test_the_replay_works_in_a_browser(browser: Any, complex_replay: tuple[Path, Path]) -> None:
    from selenium.webdriver.common.action_chains import ActionChains
    from selenium.webdriver.common.by import By

    page, trace = complex_replay
    rows = trace_rows(trace)
    browser.get(page.resolve().as_uri())
    errors = [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    assert not errors, errors
    palette = browser.execute_script("return DATA.palette")
    walls = browser.execute_script(INK_PIXELS, palette["wall"])
    assert walls > 1000, f"only {walls} wall pixels: the canvas is blank or wrong"

    # Scrub with the timeline, as a user drags it: the drawn follower is the trace row.
    for step in (0, 123, len(rows) - 1):
        browser.execute_script(
            "const s = document.getElementById('timeline'); s.value = arguments[0];"
            "s.dispatchEvent(new Event('input'));",
            step,
        )
        drawn = browser.execute_script("return replay.state.drawn")
        assert drawn["step"] == step
        assert drawn["follower"][0] == rows[step][3:5], (step, drawn, rows[step][3:5])
    # One physics step forward and back with the buttons.
    browser.find_element(By.ID, "back").click()
    assert browser.execute_script("return replay.state.drawn.step") == len(rows) - 2
    browser.find_element(By.ID, "forward").click()
    assert browser.execute_script("return replay.state.drawn.step") == len(rows) - 1

    # An overlay toggles: the boids' pixels go and come back.
    browser.execute_script("replay.seek(240)")
    boids = browser.execute_script(INK_PIXELS, palette["boid"])
    assert boids > 50, f"{boids} boid pixels at step 240"
    toggle = browser.find_element(By.CSS_SELECTOR, "[data-overlay=boids]")
    toggle.click()
    assert browser.execute_script("return replay.state.overlays.boids") is False
    assert browser.execute_script(INK_PIXELS, palette["boid"]) == 0
    toggle.click()
    assert browser.execute_script(INK_PIXELS, palette["boid"]) == boids

    # The timeline marks the reach and the deepest penetration, and a mark seeks.
    marks = browser.find_elements(By.CSS_SELECTOR, ".mark")
    assert sorted(m.text for m in marks) == ["deepest", "reach"]
    reach = next(m for m in marks if m.text == "reach")
    browser.execute_script("arguments[0].click()", reach)
    assert browser.execute_script("return replay.state.drawn.step") == int(
        reach.get_attribute("data-step")
    )
    readout = browser.find_element(By.ID, "readout").text
    assert "penetration" in readout and "contacts" in readout

    # Zoom with the wheel and pan by dragging change the view, not the data.
    scale = browser.execute_script("return replay.state.view.scale")
    browser.execute_script(
        "const c = document.getElementById('view'), r = c.getBoundingClientRect();"
        "c.dispatchEvent(new WheelEvent('wheel', {deltaY: -400, clientX: r.left + 300,"
        " clientY: r.top + 300, cancelable: true}));"
    )
    assert browser.execute_script("return replay.state.view.scale") > 1.5 * scale
    before = browser.execute_script("return replay.state.view.x")
    canvas = browser.find_element(By.ID, "view")
    ActionChains(browser).drag_and_drop_by_offset(canvas, 60, 0).perform()
    assert browser.execute_script("return replay.state.view.x") == pytest.approx(before + 60, abs=2)
    drawn = browser.execute_script("return replay.state.drawn")
    assert drawn["follower"][0] == rows[drawn["step"]][3:5]
    browser.find_element(By.ID, "fit").click()
    assert browser.execute_script("return replay.state.view.scale") == pytest.approx(scale)

    # Playing moves the clock on.
    browser.execute_script("replay.seek(0); replay.setPlaying(true)")
    time.sleep(0.5)
    browser.execute_script("replay.setPlaying(false)")
    assert browser.execute_script("return replay.state.drawn.step") > 5
    assert not [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]

    shot = os.environ.get(SCREENSHOT)
    if shot:
        browser.execute_script("replay.seek(240)")
        browser.save_screenshot(shot)  # the README's picture: docs/replay.png


MEMBER_PIXEL = """
const c = document.getElementById('view'), g = c.getContext('2d'), v = replay.state.view;
const [x, y] = arguments[0];
const px = Math.round(v.x + x * v.scale), py = Math.round(c.height - (v.y + y * v.scale));
const d = g.getImageData(px, py, 1, 1).data;
return '#' + [d[0], d[1], d[2]].map(n => n.toString(16).padStart(2, '0')).join('');
"""


def test_the_squad_replay_has_a_legend_and_marks_inside_the_timeline(
    browser: Any, squad_replay: tuple[Path, Path, dict[str, Any]]
) -> None:
    from selenium.webdriver.common.by import By

    page, _, result = squad_replay
    data = embedded(page)
    inks = [f["ink"] for f in data["world"]["followers"]]
    browser.get(page.resolve().as_uri())
    assert not [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]

    # The legend: one entry per member, its swatch in the member's colour, its index
    # and its controller.
    entries = browser.find_elements(By.CSS_SELECTOR, "#legend .legend-member")
    assert len(entries) == 5
    for i, entry in enumerate(entries):
        assert entry.text.split()[:2] == [f"f{i}", result["followers"][i]["controller"]]
        swatch = entry.find_element(By.CSS_SELECTOR, ".swatch")
        colour = browser.execute_script(
            "const c = getComputedStyle(arguments[0]).backgroundColor.match(/\\d+/g);"
            "return '#' + c.slice(0, 3)"
            ".map(n => Number(n).toString(16).padStart(2, '0')).join('');",
            swatch,
        )
        assert colour == inks[i], i

    # Each member is drawn in its colour (the command arrow, drawn over f0, off).
    browser.execute_script("replay.state.overlays.command = false; replay.seek(0)")
    drawn = browser.execute_script("return replay.state.drawn.follower")
    assert [browser.execute_script(MEMBER_PIXEL, p) for p in drawn] == inks

    # A mark per member's reach and the squad's, none for penetration; every label
    # inside the timeline's box (f0's is at step 0) and none over another.
    marks = browser.find_elements(By.CSS_SELECTOR, ".mark")
    assert sorted(m.text for m in marks) == ["f0", "f1", "f2", "f3", "f4", "reach"]
    assert {int(m.get_attribute("data-step")) for m in marks if m.text == "f0"} == {0}
    box = browser.execute_script(
        "return document.getElementById('timeline-box').getBoundingClientRect()"
    )
    labels = [
        browser.execute_script(
            "return arguments[0].getBoundingClientRect()", m.find_element(By.TAG_NAME, "span")
        )
        for m in marks
    ]
    for label in labels:
        assert box["left"] <= label["left"] and label["right"] <= box["right"], (label, box)
        assert label["bottom"] <= box["bottom"] + 0.5, (label, box)
    for k, a in enumerate(labels):
        for b in labels[k + 1 :]:
            apart = (
                a["right"] <= b["left"]
                or b["right"] <= a["left"]
                or a["bottom"] <= b["top"]
                or b["bottom"] <= a["top"]
            )
            assert apart, (a, b)


DOOR_PIXEL = """
const c = document.getElementById('view'), g = c.getContext('2d'), v = replay.state.view;
const [x, y] = arguments[0];
const px = Math.round(v.x + x * v.scale), py = Math.round(c.height - (v.y + y * v.scale));
const d = g.getImageData(px, py, 1, 1).data;
return '#' + [d[0], d[1], d[2]].map(n => n.toString(16).padStart(2, '0')).join('');
"""


DOOR_TINT = """
const c = document.getElementById('view'), g = c.getContext('2d'), v = replay.state.view;
const [x, y0, y1] = arguments[0], want = arguments[1];
const ink = [1, 3, 5].map(i => parseInt(want.slice(i, i + 2), 16));
const px = Math.round(v.x + x * v.scale);
const top = Math.round(c.height - (v.y + y1 * v.scale));
const bottom = Math.round(c.height - (v.y + y0 * v.scale));
const d = g.getImageData(px - 2, top, 5, bottom - top).data;
let n = 0;
for (let i = 0; i < d.length; i += 4) {
  // nearer the door's colour than the background's by its green, which differs most
  if (Math.abs(d[i + 1] - ink[1]) < 100) n++;
}
return n;
"""


@pytest.fixture(scope="module")
def door_replay(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """The bundled door_shuts (its door shut from 1.5 s to 8 s): replay and trace."""
    out = tmp_path_factory.mktemp("door")
    page, trace = out / "door.html", out / "door.csv"
    assert main(["run", "door_shuts", "--html", str(page), "--trace", str(trace)]) == 0
    return page, trace


def test_the_page_carries_each_door_s_state_at_every_step(door_replay: tuple[Path, Path]) -> None:
    page, trace = door_replay
    data = embedded(page)
    with trace.open(newline="") as f:
        header = next(csv.reader(f))
    rows = np.array(trace_rows(trace))
    states = decode(data["doors"], "u1").reshape(data["steps"], 1)
    assert np.array_equal(states[:, 0], rows[:, header.index("door0_shut")].astype(np.uint8))
    assert 0 < states.sum() < data["steps"]  # shut for a while, open before and after
    (door,) = data["world"]["doors"]
    assert door == {
        "capsules": [],
        "polygons": [[[19.5, 17.0], [20.5, 17.0], [20.5, 23.0], [19.5, 23.0]]],
    }
    assert data["palette"]["door"] not in (data["palette"]["wall"], data["palette"]["background"])


def test_the_replay_draws_a_door_shut_and_open(
    browser: Any, door_replay: tuple[Path, Path]
) -> None:
    from selenium.webdriver.common.by import By

    page, _ = door_replay
    data = embedded(page)
    states = decode(data["doors"], "u1")
    shut, open_ = int(np.flatnonzero(states)[0]), int(np.flatnonzero(states == 0)[0])
    browser.get(page.resolve().as_uri())
    assert not [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    palette = browser.execute_script("return DATA.palette")
    browser.execute_script("replay.state.overlays.rings = false")
    for step, ink, drawn in ((shut, "door", True), (open_, "background", False)):
        browser.execute_script("replay.seek(arguments[0])", step)
        assert browser.execute_script("return replay.state.drawn.doors") == [drawn]
        assert browser.execute_script(DOOR_PIXEL, [20.0, 20.0]) == palette[ink], step
    # Open, its outline is still there, drawn in the door colour across its face at
    # x = 19.5 (a thin, anti-aliased line: the window holds pixels tinted by it); the
    # readout says so too.
    tinted = browser.execute_script(DOOR_TINT, [19.5, 18.5, 21.5], palette["door"])
    assert tinted > 20, tinted
    assert "doors   0 open" in browser.find_element(By.ID, "readout").text
    legend = browser.find_elements(By.CSS_SELECTOR, "#legend .legend-door")
    assert len(legend) == 1 and "door" in legend[0].text


# ---------------------------------------------------------------- bench --html


def test_each_group_replays_its_worst_and_median_episode() -> None:
    from pathfollow.viz.bench_report import chosen_episodes

    def row(seed: int, reached: bool, t: float) -> dict[str, Any]:
        return {
            "scenario": "s", "controller": "pf", "boids": 70, "latency": "ideal",
            "seed": seed, "reached": reached, "time_to_target": t if reached else None,
            "sim_time": 60.0 if not reached else t,
        }  # fmt: skip

    rows = [row(0, True, 7.0), row(1, True, 9.0), row(2, True, 8.0), row(3, True, 7.5)]
    (group,) = chosen_episodes(rows)
    assert group["worst"]["seed"] == 1 and group["median"]["seed"] == 3  # 7.0 7.5 8.0 9.0
    assert group["unreached"] == [] and group["unreached_count"] == 0
    rows += [row(4, False, 0.0), row(5, False, 0.0)]  # unreached: the worst, whatever the times
    (group,) = chosen_episodes(rows)
    assert group["worst"]["seed"] == 4 and group["median"]["seed"] == 2
    assert [r["seed"] for r in group["unreached"]] == [4, 5] and group["unreached_count"] == 2


@pytest.fixture(scope="module")
def bench_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("bench")
    args = ["bench", "--scenarios", "moving", "complex", "--controllers", "pf", "direct"]
    assert main([*args, "--boids", "70", "--runs", "3", "--out", str(out), "--html"]) == 0
    return out


def test_bench_html_links_replays_of_the_episodes_it_ran(bench_report: Path) -> None:
    from pathfollow.experiments.bench.results import read_results

    text = (bench_report / "report.html").read_text(encoding="utf-8")
    links = sorted(set(re.findall(r'href="(replays/[^"]+)"', text)))
    assert len(links) >= 4 and '<img src="plot.png"' in text and "<table>" in text
    rows = {
        (r["scenario"], r["controller"], r["seed"]): r
        for r in read_results(bench_report / "results.csv")
    }
    for link in links:
        data = embedded(bench_report / link)
        row = rows[(data["world"]["name"], data["controller"], data["seed"])]
        assert data["result"]["time_to_target"] == row["time_to_target"], link  # the same run
        assert data["steps"] == row["steps"] + 1


@pytest.fixture(scope="module")
def suite_report(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The generated suite, one world per family and difficulty, `pf` only."""
    out = tmp_path_factory.mktemp("suite")
    args = ["bench", "--suite", "standard", "--runs", "1", "--controllers", "pf"]
    assert main([*args, "--out", str(out), "--html"]) == 0
    return out


def test_the_suite_report_opens_and_a_link_leads_to_its_replay(
    browser: Any, suite_report: Path
) -> None:
    from selenium.webdriver.common.by import By

    browser.get((suite_report / "report.html").resolve().as_uri())
    assert not [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
    rows = browser.find_elements(By.CSS_SELECTOR, "table:first-of-type tr")
    assert len(rows) == 1 + 24  # a header, then the 8 families x 3 difficulties
    assert browser.find_element(By.CSS_SELECTOR, "img").get_attribute("naturalWidth") != "0"
    link = browser.find_elements(By.CSS_SELECTOR, "td a")[-1]
    target = link.get_attribute("href")
    link.click()
    assert browser.current_url == target
    data = embedded(Path(target.removeprefix("file://")))
    assert browser.execute_script("return replay.steps") == data["steps"]
    assert not [e for e in browser.get_log("browser") if e["level"] == "SEVERE"]
