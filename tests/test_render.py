"""Tests for pathfollow.viz.render: geometry of the image, pixels, GIF timing, atomic files."""

from __future__ import annotations

import os

os.environ.setdefault("SDL_VIDEODRIVER", "dummy")
os.environ.setdefault("SDL_AUDIODRIVER", "dummy")
os.environ.setdefault("PYGAME_HIDE_SUPPORT_PROMPT", "1")

import copy
import math
import subprocess
import sys
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from PIL import GifImagePlugin, Image

from pathfollow.episode.frame import Frame
from pathfollow.model.scenario import Scenario, parse_scenario
from pathfollow.viz.frames import FrameDirWriter, GifWriter
from pathfollow.viz.palette import PALETTE, Ink
from pathfollow.viz.raster import Renderer

RAW: dict[str, Any] = {
    "scenario": {"name": "t", "size": [40.0, 40.0]},
    "player": {"position": [35.0, 35.0]},
    "follower": {"position": [3.0, 3.0]},
    "walls": [
        {"polyline": [[10.0, 0.0], [10.0, 25.0]], "thickness": 1.0},
        {"box": {"center": [20.0, 20.0], "size": [4.0, 10.0], "angle": 30.0}},
        {"polygon": [[25.0, 5.0], [30.0, 5.0], [27.5, 9.0]]},
    ],
    "obstacles": [
        {"box": {"size": [2.0, 2.0]}, "path": [[15.0, 30.0], [25.0, 30.0]], "speed": 2.0},
        {"circle": {"radius": 1.0}, "path": [[5.0, 35.0], [5.0, 30.0]], "speed": 1.0},
    ],
}
EMPTY_SPOT = (33.0, 12.0)  # world point 3 units from any ring and far from everything else


def make_scenario(raw: dict[str, Any] | None = None) -> Scenario:
    return parse_scenario(copy.deepcopy(RAW if raw is None else raw), "test.toml")


@pytest.fixture(scope="module")
def scenario() -> Scenario:
    return make_scenario()


def make_frame(follower: tuple[float, float] = (3.0, 3.0), **changes: Any) -> Frame:
    fields: dict[str, Any] = {
        "t": 3.25,
        "player": (35.0, 35.0),
        "follower": follower,
        "obstacles": ((15.0, 30.0), (5.0, 35.0)),
        "trail": ((3.0, 3.0), follower),
        "reached": False,
        "controller": "direct",
    }
    fields.update(changes)
    return Frame(**fields)


def pixel(r: Renderer, world: tuple[float, float]) -> int:
    """Palette index at a world point, read back from indexed_bytes()."""
    w, h = r.size
    px = int(world[0] * r.scale)
    py = int(h - world[1] * r.scale)
    return r.indexed_bytes()[py * w + px]


def count(r: Renderer, ink: Ink) -> int:
    return r.indexed_bytes().count(bytes([ink]))


def rgb(indexed: bytes, size: tuple[int, int]) -> np.ndarray:
    """What a viewer shows for palette indices: (h, w, 3) RGB."""
    lut = np.array(PALETTE, dtype=np.uint8)
    return lut[np.frombuffer(indexed, dtype=np.uint8)].reshape(size[1], size[0], 3)


# ----------------------------------------------------------------------------- palette, size


def test_palette_is_small_and_unambiguous() -> None:
    assert len(PALETTE) <= 32  # a 5-bit GIF colour table
    assert len(set(PALETTE)) == len(PALETTE)  # RGB -> index is unique
    assert len(Ink) == len(PALETTE)


@pytest.mark.parametrize(("scale", "expected"), [(20.0, (800, 800)), (7.5, (300, 300))])
def test_image_size(scenario: Scenario, scale: float, expected: tuple[int, int]) -> None:
    r = Renderer(scenario, scale)
    assert r.size == expected == (math.ceil(40 * scale), math.ceil(40 * scale))
    r.draw(make_frame())
    assert len(r.indexed_bytes()) == expected[0] * expected[1]


def test_non_square_odd_width_is_width_by_height() -> None:
    raw = {
        "scenario": {"name": "wide", "size": [40.2, 25.0]},
        "player": {"position": [35.0, 20.0]},
        "follower": {"position": [3.0, 3.0]},
    }
    r = Renderer(make_scenario(raw), 7.5)
    assert r.size == (302, 188)  # ceil(301.5), ceil(187.5); 302 is not a multiple of 4
    r.draw(make_frame(player=(35.0, 20.0), obstacles=()))
    assert len(r.indexed_bytes()) == 302 * 188
    assert pixel(r, (3.0, 3.0)) == Ink.FOLLOWER  # rows are not skewed by surface pitch


def test_bad_arguments_are_rejected(scenario: Scenario) -> None:
    with pytest.raises(ValueError, match="unknown overlay"):
        Renderer(scenario, overlays=frozenset({"boid"}))
    with pytest.raises(ValueError, match="scale"):
        Renderer(scenario, scale=0.0)
    r = Renderer(scenario, 5.0)
    with pytest.raises(ValueError):  # one obstacle centre missing
        r.draw(make_frame(obstacles=((15.0, 30.0),)))


# ----------------------------------------------------------------------------- pixels


def test_pixels_have_the_right_colours(scenario: Scenario) -> None:
    r = Renderer(scenario, 20.0)
    r.draw(make_frame())
    assert pixel(r, (3.0, 3.0)) == Ink.FOLLOWER
    assert pixel(r, (35.0, 35.0)) == Ink.PLAYER
    assert pixel(r, (20.0, 20.0)) == Ink.WALL  # box wall centre
    assert pixel(r, (27.5, 6.5)) == Ink.WALL  # inside the triangle
    assert pixel(r, (15.0, 30.0)) == Ink.OBSTACLE  # box obstacle at its frame centre
    assert pixel(r, (5.5, 35.0)) == Ink.OBSTACLE  # circle obstacle (its centre is on a ring)
    assert pixel(r, EMPTY_SPOT) == Ink.BACKGROUND


def test_obstacles_are_drawn_where_the_frame_puts_them(scenario: Scenario) -> None:
    r = Renderer(scenario, 20.0)
    r.draw(make_frame(obstacles=((25.0, 30.0), (5.0, 30.0))))
    assert pixel(r, (25.0, 30.0)) == Ink.OBSTACLE
    assert pixel(r, (5.0, 30.0)) == Ink.OBSTACLE
    assert pixel(r, (15.0, 30.0)) == Ink.BACKGROUND  # not left over from the start position
    assert pixel(r, (5.0, 35.2)) != Ink.OBSTACLE


def test_follower_moves_and_the_old_position_is_cleared(scenario: Scenario) -> None:
    r = Renderer(scenario, 20.0)
    r.draw(make_frame(follower=(3.0, 3.0), trail=()))
    r.draw(make_frame(follower=(33.0, 12.0), trail=()))
    assert pixel(r, (33.0, 12.0)) == Ink.FOLLOWER
    assert pixel(r, (3.0, 3.0)) == Ink.BACKGROUND


def test_y_axis_points_up(scenario: Scenario) -> None:
    r = Renderer(scenario, 20.0)
    r.draw(make_frame())
    w, h = r.size
    data = r.indexed_bytes()
    column = int(10.0 * r.scale)  # the polyline wall x = 10 runs from y = 0 to y = 25
    assert data[(h - 1) * w + column] == Ink.WALL  # bottom row
    assert data[(h - 20) * w + column] == Ink.WALL  # world y = 1
    assert data[220 * w + column] == Ink.BACKGROUND  # world y = 29 (row 220 from the top)
    assert pixel(r, (3.0, 3.0)) == Ink.FOLLOWER
    assert data[60 * w + 60] == Ink.BACKGROUND  # (3, 37): where an unflipped follower would be


def test_small_scale_keeps_agents_visible(scenario: Scenario) -> None:
    r = Renderer(scenario, 2.0)  # radius 0.5 -> 1 px, drawn as at least 3 px
    r.draw(make_frame(trail=()))
    assert count(r, Ink.FOLLOWER) >= 9
    assert count(r, Ink.PLAYER) >= 9


@pytest.mark.parametrize(
    ("finished", "reached", "present", "absent"),
    [
        (False, False, set(), {Ink.REACHED, Ink.NOT_REACHED}),
        (True, False, {Ink.NOT_REACHED}, {Ink.REACHED}),
        (True, True, {Ink.REACHED}, {Ink.NOT_REACHED}),
        (False, True, {Ink.REACHED}, {Ink.NOT_REACHED}),
    ],
)
def test_caption_status(
    scenario: Scenario, finished: bool, reached: bool, present: set[Ink], absent: set[Ink]
) -> None:
    r = Renderer(scenario, 20.0)
    r.draw(make_frame(finished=finished, reached=reached))
    w, _ = r.size
    top = r.indexed_bytes()[: 40 * w]  # the caption sits in the top-left corner
    assert bytes([Ink.OUTLINE]) in top  # "t = 3.25 s" and the controller name
    for ink in present:
        assert bytes([ink]) in top
    for ink in absent:
        assert bytes([ink]) not in top


# ----------------------------------------------------------------------------- overlays


def test_boids_only_with_the_overlay(scenario: Scenario) -> None:
    boids = np.array([[30.0, 15.0], [12.0, 33.0]])
    frame = make_frame(boids=boids)
    on = Renderer(scenario, 20.0)
    on.draw(frame)
    off = Renderer(scenario, 20.0, overlays=frozenset())
    off.draw(frame)
    for b in boids:
        assert pixel(on, (b[0], b[1])) == Ink.BOID
        assert pixel(off, (b[0], b[1])) == Ink.BACKGROUND
    assert count(on, Ink.BOID) == 2 * 9  # 3 x 3 dots


def test_boids_outside_or_not_finite_are_skipped(scenario: Scenario) -> None:
    r = Renderer(scenario, 20.0)
    boids = np.array([[np.nan, 5.0], [np.inf, 1.0], [-50.0, 3.0], [30.0, 15.0]])
    r.draw(make_frame(boids=boids))
    assert count(r, Ink.BOID) == 9


@pytest.mark.parametrize(
    ("name", "ink"),
    [
        ("trail", Ink.TRAIL),
        ("boids", Ink.BOID),
        ("rings", Ink.RING),
        ("waypoint", Ink.WAYPOINT),
        ("force", Ink.FORCE),
    ],
)
def test_each_overlay_draws_its_layer(scenario: Scenario, name: str, ink: Ink) -> None:
    frame = make_frame(
        trail=((3.0, 3.0), (6.0, 3.5), (8.0, 6.0)),
        boids=np.array([[30.0, 15.0]]),
        waypoint=(6.0, 8.0),
        force=(4.0, 2.0),
    )
    only = Renderer(scenario, 20.0, overlays=frozenset({name}))
    only.draw(frame)
    none = Renderer(scenario, 20.0, overlays=frozenset())
    none.draw(frame)
    assert count(only, ink) > 0
    assert count(none, ink) == 0


def test_rings_are_at_multiples_of_the_range(scenario: Scenario) -> None:
    r = Renderer(scenario, 20.0, overlays=frozenset({"rings"}))
    r.draw(make_frame())
    w, _ = r.size
    data = r.indexed_bytes()
    column = int(35.0 * r.scale)
    # Straight down from the player (row 100): rings at 5, 10, 15, 20, 25, 30 units.
    ring_rows = [row for row in range(100, 800) if data[row * w + column] == Ink.RING]
    for k in range(1, 7):
        expected = 100 + k * 5 * 20
        assert any(abs(row - expected) <= 1 for row in ring_rows), k
    assert all(any(abs(row - (100 + k * 100)) <= 1 for k in range(1, 7)) for row in ring_rows)


def test_long_trail_is_drawn_to_its_last_point(scenario: Scenario) -> None:
    xs = np.linspace(12.0, 32.0, 5001)
    trail = tuple((float(x), 38.0) for x in xs)
    r = Renderer(scenario, 20.0, overlays=frozenset({"trail"}))
    r.draw(make_frame(trail=trail))
    assert pixel(r, (31.9, 38.0)) == Ink.TRAIL
    assert pixel(r, (12.1, 38.0)) == Ink.TRAIL
    assert pixel(r, (32.5, 38.0)) == Ink.BACKGROUND


# ----------------------------------------------------------------------------- GIF


def open_gif(path: Path) -> GifImagePlugin.GifImageFile:
    im = Image.open(path)
    assert isinstance(im, GifImagePlugin.GifImageFile)
    return im


def gif_frames(path: Path) -> tuple[GifImagePlugin.GifImageFile, list[int], list[np.ndarray]]:
    im = open_gif(path)
    durations: list[int] = []
    images: list[np.ndarray] = []
    for i in range(im.n_frames):
        im.seek(i)
        durations.append(im.info["duration"])
        images.append(np.asarray(im.convert("RGB")))
    return im, durations, images


def rendered_frames(scenario: Scenario, n: int, scale: float = 5.0) -> list[bytes]:
    r = Renderer(scenario, scale)
    out = []
    for k in range(n):
        follower = (3.0 + 2.0 * k, 3.0 + 0.5 * k)
        r.draw(make_frame(follower=follower, t=0.05 * k, trail=((3.0, 3.0), follower)))
        out.append(r.indexed_bytes())
    return out


def test_gif_frames_timing_and_pixels(scenario: Scenario, tmp_path: Path) -> None:
    frames = rendered_frames(scenario, 12)
    size = (200, 200)
    writer = GifWriter(size, 1 / 20)
    for data in frames:
        writer.add(data)
    assert writer.frame_count == 12
    path = tmp_path / "episode.gif"
    writer.save(path)
    im, durations, images = gif_frames(path)
    assert im.n_frames == 12
    assert im.size == size
    assert im.info["loop"] == 0
    assert abs(sum(durations) - 12 * 50) <= 10
    for data, image in zip(frames, images, strict=True):
        assert np.array_equal(image, rgb(data, size))  # delta frames decode to the full image
    assert sorted(os.listdir(tmp_path)) == ["episode.gif"]


def test_gif_delays_track_simulated_time(scenario: Scenario, tmp_path: Path) -> None:
    frames = rendered_frames(scenario, 30, scale=2.0)
    writer = GifWriter((80, 80), 1 / 30)
    for data in frames:
        writer.add(data)
    writer.save(tmp_path / "a.gif")
    _, durations, _ = gif_frames(tmp_path / "a.gif")
    assert len(durations) == 30
    assert durations[:6] == [30, 40, 30, 30, 40, 30]
    assert abs(sum(durations) - 1000) <= 10
    assert all(d >= 20 for d in durations)


def test_gif_short_intervals_drop_frames_but_keep_real_speed_and_the_last_frame(
    scenario: Scenario, tmp_path: Path
) -> None:
    frames = rendered_frames(scenario, 60, scale=2.0)
    writer = GifWriter((80, 80), 1 / 60)
    for data in frames:
        writer.add(data)
    writer.save(tmp_path / "fast.gif")
    im, durations, images = gif_frames(tmp_path / "fast.gif")
    assert writer.frame_count == 60
    assert im.n_frames < 60
    assert all(d >= 20 for d in durations)
    assert abs(sum(durations) - 1000) <= 10
    assert np.array_equal(images[-1], rgb(frames[-1], (80, 80)))


def test_gif_identical_frames_are_merged(scenario: Scenario, tmp_path: Path) -> None:
    frames = rendered_frames(scenario, 3, scale=2.0)
    writer = GifWriter((80, 80), 1 / 20)
    for data in frames:
        for _ in range(4):
            writer.add(data)
    writer.save(tmp_path / "m.gif")
    im, durations, images = gif_frames(tmp_path / "m.gif")
    assert writer.frame_count == 12
    assert im.n_frames == 3
    assert durations == [200, 200, 200]
    for data, image in zip(frames, images, strict=True):
        assert np.array_equal(image, rgb(data, (80, 80)))


def test_gif_rejects_wrong_sizes_and_empty_saves(tmp_path: Path) -> None:
    writer = GifWriter((10, 10), 0.1)
    with pytest.raises(ValueError):
        writer.add(bytes(99))
    with pytest.raises(ValueError, match="no frames"):
        writer.save(tmp_path / "x.gif")
    with pytest.raises(ValueError):
        GifWriter((10, 10), 0.0)
    assert os.listdir(tmp_path) == []


def test_gif_holds_of_a_long_frame_are_bounded(scenario: Scenario, tmp_path: Path) -> None:
    """A frame due 10^6 s after the first (a frame rate of 10^-6) holds the first image
    with at most MAX_HOLD_FRAMES empty frames, not 10^8 cs / 65535 = 1526 of them."""
    from pathfollow.viz.gif import MAX_DELAY_CS, MAX_HOLD_FRAMES

    first, second = rendered_frames(scenario, 2, scale=2.0)
    writer = GifWriter((80, 80), 1e6)
    writer.add(first)
    writer.add(second)
    writer.save(tmp_path / "long.gif")
    im, durations, images = gif_frames(tmp_path / "long.gif")
    assert im.n_frames == MAX_HOLD_FRAMES + 2  # the first, its holds, the second
    assert durations[: MAX_HOLD_FRAMES + 1] == [MAX_DELAY_CS * 10] * (MAX_HOLD_FRAMES + 1)
    assert np.array_equal(images[MAX_HOLD_FRAMES], rgb(first, (80, 80)))
    assert np.array_equal(images[-1], rgb(second, (80, 80)))


def test_an_interrupt_stops_the_gif_hold_loop(scenario: Scenario) -> None:
    from pathfollow.base import interrupt

    first, second = rendered_frames(scenario, 2, scale=2.0)
    writer = GifWriter((80, 80), 1e6)
    writer.add(first)
    interrupt.request()
    try:
        with pytest.raises(KeyboardInterrupt):
            writer.add(second)
    finally:
        interrupt.take()


def test_member_colours_are_one_list_for_every_picture() -> None:
    from pathfollow.viz.palette import SQUAD_INKS, follower_ink, hex_colour

    assert [follower_ink(i) for i in range(7)] == [Ink.FOLLOWER, *SQUAD_INKS, *SQUAD_INKS]
    assert hex_colour(Ink.FOLLOWER) == "#{:02x}{:02x}{:02x}".format(*PALETTE[Ink.FOLLOWER])
    squad = make_scenario(
        {
            "scenario": {"name": "five", "size": [30.0, 10.0]},
            "player": {"position": [27.0, 5.0]},
            "followers": [{"position": [3.0 + 5.0 * k, 5.0]} for k in range(5)],
        }
    )
    r = Renderer(squad, 10.0)
    positions = [(3.0 + 5.0 * k, 5.0) for k in range(5)]
    r.draw(make_frame(positions[0], player=(27.0, 5.0), obstacles=(), others=positions[1:]))
    assert [pixel(r, p) for p in positions] == [follower_ink(k) for k in range(5)]


# ----------------------------------------------------------------------------- canvas


@pytest.mark.parametrize(
    ("world", "scale", "asked"),
    [
        ((40.0, 40.0), 1000.0, "a 40000 x 40000 px canvas"),  # over the area
        ((40.0, 40.0), 1e308, "a 4e+309 x 4e+309 px canvas"),  # past a float
        ((2000.0, 4.0), 40.0, "a 80000 x 160 px canvas"),  # over a side
        ((16385.0, 1.0), 1.0, "a 16385 x 1 px canvas"),
    ],
)
def test_a_canvas_past_the_limits_is_refused(
    world: tuple[float, float], scale: float, asked: str
) -> None:
    from pathfollow.viz.canvas import canvas_problem, canvas_size, max_scale

    problem = canvas_problem(world, scale)
    assert problem is not None and problem.startswith(f"{asked} is too large (at most 16384")
    best = max_scale(world)
    assert f"at most {best:g} px a unit" in problem
    assert canvas_problem(world, best) is None  # the advice fits
    w, h = canvas_size(world, best)
    assert w <= 16384 and h <= 16384 and w * h <= 50_000_000
    with pytest.raises(ValueError, match="too large"):
        Renderer(
            parse_scenario(
                {
                    "scenario": {"name": "w", "size": list(world)},
                    "player": {"position": [world[0] - 0.6, world[1] / 2]},
                    "follower": {"position": [0.6, world[1] / 2]},
                },
                "w.toml",
            ),
            scale,
        )


def test_the_largest_canvas_is_allowed() -> None:
    from pathfollow.viz.canvas import canvas_problem

    assert canvas_problem((16384.0, 1.0), 1.0) is None
    assert canvas_problem((7070.0, 7070.0), 1.0) is None  # 49,984,900 px
    assert canvas_problem((7072.0, 7071.0), 1.0) is not None  # 50,006,112 px


class _FullDisk:
    """A file that accepts `budget` bytes, then fails like a full disk."""

    def __init__(self, fh: Any, budget: int) -> None:
        self._fh = fh
        self.budget = budget
        self.written = 0

    def write(self, data: bytes) -> int:
        if self.written + len(data) > self.budget:
            raise OSError(28, "No space left on device")
        self.written += len(data)
        return int(self._fh.write(data))

    def __getattr__(self, name: str) -> Any:
        return getattr(self._fh, name)

    def __enter__(self) -> _FullDisk:
        return self

    def __exit__(self, *exc: object) -> None:
        self._fh.close()


def test_gif_save_is_atomic(
    scenario: Scenario, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "episode.gif"
    path.write_bytes(b"old gif")
    writer = GifWriter((200, 200), 1 / 20)
    for data in rendered_frames(scenario, 4):
        writer.add(data)
    opened: list[_FullDisk] = []
    real_fdopen = os.fdopen

    def failing_fdopen(fd: int, *args: Any, **kwargs: Any) -> _FullDisk:
        f = _FullDisk(real_fdopen(fd, *args, **kwargs), budget=500)
        opened.append(f)
        return f

    monkeypatch.setattr(os, "fdopen", failing_fdopen)
    with pytest.raises(OSError, match="No space"):
        writer.save(path)
    monkeypatch.undo()
    assert opened and opened[0].written > 0  # it failed part-way through the file
    assert path.read_bytes() == b"old gif"
    assert os.listdir(tmp_path) == ["episode.gif"]
    writer.save(path)  # and the writer still works
    assert open_gif(path).n_frames == 4


def test_save_onto_a_directory_fails_cleanly(scenario: Scenario, tmp_path: Path) -> None:
    (tmp_path / "taken").mkdir()
    writer = GifWriter((200, 200), 1 / 20)
    writer.add(rendered_frames(scenario, 1)[0])
    with pytest.raises(OSError):
        writer.save(tmp_path / "taken")
    assert os.listdir(tmp_path) == ["taken"]
    assert os.listdir(tmp_path / "taken") == []


# ----------------------------------------------------------------------------- PNG


def test_frame_dir_writer(scenario: Scenario, tmp_path: Path) -> None:
    directory = tmp_path / "out" / "frames"  # created, parents too
    r = Renderer(scenario, 7.5)
    writer = FrameDirWriter(directory)
    expected = []
    for k in range(3):
        r.draw(make_frame(follower=(3.0 + 5 * k, 3.0)))
        writer.add(r)
        expected.append(r.indexed_bytes())
    assert writer.frame_count == 3
    names = sorted(os.listdir(directory))  # listdir shows hidden temporary files too
    assert names == ["frame_00000.png", "frame_00001.png", "frame_00002.png"]
    for name, data in zip(names, expected, strict=True):
        with Image.open(directory / name) as im:
            assert im.format == "PNG"
            assert im.size == (300, 300)
            assert im.mode == "P"
            assert im.tobytes() == data
            assert bytes(im.getpalette() or [])[: 3 * len(PALETTE)] == bytes(
                c for rgb_ in PALETTE for c in rgb_
            )


@pytest.mark.parametrize("failure", ["disk full", "pillow raises"])
def test_png_save_is_atomic(
    scenario: Scenario, tmp_path: Path, monkeypatch: pytest.MonkeyPatch, failure: str
) -> None:
    path = tmp_path / "frame.png"
    path.write_bytes(b"old png")
    r = Renderer(scenario, 5.0)
    r.draw(make_frame())
    if failure == "disk full":
        real_fdopen = os.fdopen
        monkeypatch.setattr(
            os, "fdopen", lambda fd, *a, **k: _FullDisk(real_fdopen(fd, *a, **k), 100)
        )
    else:

        def broken_save(self: Image.Image, fp: Any, *args: Any, **kwargs: Any) -> None:
            fp.write(b"\x89PNG partial")  # render.py hands Pillow an open file
            raise RuntimeError("encoder crashed")

        monkeypatch.setattr(Image.Image, "save", broken_save)
    with pytest.raises((OSError, RuntimeError)):
        r.save_png(path)
    monkeypatch.undo()
    assert path.read_bytes() == b"old png"
    assert os.listdir(tmp_path) == ["frame.png"]


# ----------------------------------------------------------------------------- lazy import

_LAZY_CHECK = """
import os, sys
import pathfollow.viz.render as render
from pathfollow.model.scenario import parse_scenario
assert "pygame" not in sys.modules, "pygame imported by `import pathfollow.viz.render`"
raw = {"scenario": {"name": "t", "size": [10.0, 10.0]},
       "player": {"position": [8.0, 8.0]}, "follower": {"position": [2.0, 2.0]}}
render.Renderer(parse_scenario(raw, "t.toml"), 4.0)
assert "pygame" in sys.modules
assert os.environ["SDL_VIDEODRIVER"] == "dummy"
assert os.environ["SDL_AUDIODRIVER"] == "dummy"
print("ok")
"""


def test_import_does_not_import_pygame() -> None:
    env = {
        k: v
        for k, v in os.environ.items()
        if k not in ("SDL_VIDEODRIVER", "SDL_AUDIODRIVER", "PYGAME_HIDE_SUPPORT_PROMPT")
    }
    done = subprocess.run(
        [sys.executable, "-c", _LAZY_CHECK],
        env=env,
        capture_output=True,
        text=True,
        timeout=60,
        check=False,
    )
    assert done.returncode == 0, done.stderr
    assert done.stdout == "ok\n"  # no pygame banner on stdout
    assert "ALSA" not in done.stderr
