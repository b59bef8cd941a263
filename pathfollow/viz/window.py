"""A plain window that shows RGB arrays: the `human` render mode of pathfollow.envs.

It needs a real display (SDL picks it from `DISPLAY` or `WAYLAND_DISPLAY`); when the
headless renderer has already chosen SDL's dummy driver in this process, the window
opens on it and shows nothing: use `pathfollow play` for a live view.
"""

from __future__ import annotations

from typing import Any

import numpy as np


class RgbWindow:
    """Opens on the first `show`; `close` shuts it. Needs a display."""

    def __init__(self) -> None:
        self._screen: Any = None

    def show(self, pixels: np.ndarray) -> None:
        import pygame

        if self._screen is None:
            pygame.display.init()
            self._screen = pygame.display.set_mode((pixels.shape[1], pixels.shape[0]))
        surface = pygame.surfarray.make_surface(np.ascontiguousarray(pixels.transpose(1, 0, 2)))
        self._screen.blit(surface, (0, 0))
        pygame.event.pump()
        pygame.display.flip()

    def close(self) -> None:
        if self._screen is not None:
            import pygame

            pygame.display.quit()
            self._screen = None
