"""Controller registry: name -> factory, built from the one table of controllers
(`pathfollow.model.controller_names.CONTROLLERS`). `make_controller` names the valid
choices on error.

Each factory imports its controller's module when it is first called, so a command
that runs one controller does not import the others (`pathfollow run` with `pf` loads
neither astar, dpc nor orca).
"""

from __future__ import annotations

import importlib
from collections.abc import Callable

from pathfollow.agents.controllers.base import Controller
from pathfollow.base.errors import InputError
from pathfollow.model.controller_names import (
    CONTROLLER_NAMES,
    CONTROLLERS,
    DEFAULT_CONTROLLER,
    available,
)


def _factory(name: str) -> Callable[[], Controller]:
    """The controller of table entry `name`, its module imported on the first call."""
    entry = CONTROLLERS[name]

    def make() -> Controller:
        module = importlib.import_module(f"{__name__}.{entry.module}")
        cls = getattr(module, entry.cls)
        if entry.preset is None:
            made: Controller = cls()
        else:
            made = cls(getattr(module, entry.preset), name=name)
        return made

    return make


# The controllers this installation can run (astar-orca needs pathfollow[orca]).
_REGISTRY: dict[str, Callable[[], Controller]] = {
    name: _factory(name) for name in CONTROLLER_NAMES if available(name)
}
ORCA_AVAILABLE = "astar-orca" in _REGISTRY


def controller_names() -> list[str]:
    """The controllers this installation can run (astar-orca needs pathfollow[orca])."""
    return sorted(_REGISTRY)


def make_controller(name: str) -> Controller:
    """A new controller by name; an unknown or unavailable name is the user's mistake."""
    try:
        factory = _REGISTRY[name]
    except KeyError:
        extra = CONTROLLERS[name].extra if name in CONTROLLERS else None
        if extra is not None:
            raise InputError.message(
                f"{name} needs the optional extra: pip install 'pathfollow[{extra}]'"
            ) from None
        valid = ", ".join(controller_names())
        raise InputError.message(f"unknown controller {name!r} (valid: {valid})") from None
    return factory()


UnknownControllerError = InputError  # the name callers used; the one input-error type


__all__ = [
    "DEFAULT_CONTROLLER",
    "Controller",
    "UnknownControllerError",
    "controller_names",
    "make_controller",
]
