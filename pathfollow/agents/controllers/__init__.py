"""Controller registry: name -> factory. `make_controller` names the valid choices on error."""

from __future__ import annotations

import importlib.util
from collections.abc import Callable

from pathfollow.agents.controllers.astar import AStarController
from pathfollow.agents.controllers.base import Controller
from pathfollow.agents.controllers.direct import DirectController
from pathfollow.agents.controllers.dpc import DpcController
from pathfollow.agents.controllers.orca import OrcaController
from pathfollow.agents.controllers.potential import PAPER, PotentialFieldController

_REGISTRY: dict[str, Callable[[], Controller]] = {
    "astar": AStarController,
    "direct": DirectController,
    "dpc": DpcController,
    "pf": PotentialFieldController,
    "pf-paper": lambda: PotentialFieldController(PAPER, name="pf-paper"),
}
# The engine-style baseline needs the optional extra pathfollow[orca] (RVO2 via pyrvo).
ORCA_AVAILABLE = importlib.util.find_spec("pyrvo") is not None
if ORCA_AVAILABLE:
    _REGISTRY["astar-orca"] = OrcaController

# The best controller we have; `run` uses it when neither the file nor a flag names one.
DEFAULT_CONTROLLER = "pf"


class UnknownControllerError(ValueError):
    pass


def controller_names() -> list[str]:
    return sorted(_REGISTRY)


def make_controller(name: str) -> Controller:
    try:
        factory = _REGISTRY[name]
    except KeyError:
        if name == "astar-orca":
            raise UnknownControllerError(
                "astar-orca needs the optional extra: pip install 'pathfollow[orca]'"
            ) from None
        valid = ", ".join(controller_names())
        raise UnknownControllerError(f"unknown controller {name!r} (valid: {valid})") from None
    return factory()


__all__ = [
    "DEFAULT_CONTROLLER",
    "Controller",
    "UnknownControllerError",
    "controller_names",
    "make_controller",
]
