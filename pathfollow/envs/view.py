"""`render()` of both environments: the renderer of `pathfollow run --gif`, as an RGB
array (`render_mode="rgb_array"`) or in a window (`"human"`).

The picture is the world as the episode stands: walls, obstacles, boids, the player
and every follower (a squad's members in their own colours). A new renderer is made
when the episode's world changes (a `[vary]` or family draw at reset). Drawing lives
in pathfollow.viz, imported on the first render, so an env that never renders never
loads pygame.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from pathfollow.episode.runner import Episode
from pathfollow.model.scenario import Scenario

RENDER_MODES = ("rgb_array", "human")
RENDER_FPS = 20  # metadata["render_fps"]: a human window is shown at most this often


def check_render_mode(render_mode: str | None) -> None:
    """ValueError unless `render_mode` is None or one of RENDER_MODES."""
    if render_mode is not None and render_mode not in RENDER_MODES:
        raise ValueError(f"render_mode={render_mode!r}: must be None, 'rgb_array' or 'human'")


def same_world(a: Scenario, b: Scenario) -> bool:
    """Whether a renderer made for `a` draws `b` (the same scenario, or an equal one)."""
    return a is b or a == b


class EnvView:
    """Draws an episode for an env's `render_mode`; `close` shuts its window."""

    def __init__(self, render_mode: str | None) -> None:
        check_render_mode(render_mode)
        self.render_mode = render_mode
        self._renderer: Any = None
        self._window: Any = None

    def render(self, ep: Episode | None) -> np.ndarray | None:
        """The (H, W, 3) uint8 picture in rgb_array mode; None in human mode (the
        picture goes to the window), without a render mode and before a reset."""
        if self.render_mode is None or ep is None:
            return None
        from pathfollow.viz.raster import Renderer

        if self._renderer is None or not same_world(self._renderer.scenario, ep.scenario):
            self._renderer = Renderer(ep.scenario)
        self._renderer.draw(ep.frame(finished=False))
        pixels: np.ndarray = self._renderer.rgb_array()
        if self.render_mode == "rgb_array":
            return pixels
        if self._window is None:
            from pathfollow.viz.window import RgbWindow

            self._window = RgbWindow()
        self._window.show(pixels)
        return None

    def close(self) -> None:
        """Shut the human window, if one is open."""
        if self._window is not None:
            self._window.close()
            self._window = None

    def __getstate__(self) -> dict[str, Any]:
        # Copies (SuperSuit's vector envs pickle the env) draw with their own renderer.
        return {"render_mode": self.render_mode, "_renderer": None, "_window": None}
