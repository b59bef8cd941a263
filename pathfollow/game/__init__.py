"""Followers a game can use: `Squad` on the game's own pymunk space (squad.py), its
`Follower`s (follower.py) and the level read off the space (space_level.py)."""

from __future__ import annotations

from typing import TYPE_CHECKING

from pathfollow._lazy import lazy_exports

_EXPORTS = {
    "Follower": "pathfollow.game.follower",
    "FollowerSettings": "pathfollow.game.follower",
    "Squad": "pathfollow.game.squad",
    "read_space": "pathfollow.game.space_level",
}
__getattr__ = lazy_exports(__name__, _EXPORTS)
__all__ = ["Follower", "FollowerSettings", "Squad", "read_space"]

if TYPE_CHECKING:
    from pathfollow.game.follower import Follower, FollowerSettings
    from pathfollow.game.space_level import read_space
    from pathfollow.game.squad import Squad
