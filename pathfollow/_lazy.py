"""Lazy re-exports (PEP 562 module `__getattr__`), so importing a package stays cheap.

`pathfollow` and `pathfollow.testing` name their public objects here without importing
the physics, numba or pygame until one is used: the pytest entry point and
`pathfollow list` import the package on every start.
"""

from __future__ import annotations

import importlib
from collections.abc import Callable, Mapping
from typing import Any


def lazy_exports(package: str, exports: Mapping[str, str]) -> Callable[[str], Any]:
    """A module `__getattr__` resolving each name in `exports` (name -> module) on first use."""

    def __getattr__(name: str) -> Any:
        try:
            module = exports[name]
        except KeyError:
            raise AttributeError(f"module {package!r} has no attribute {name!r}") from None
        return getattr(importlib.import_module(module), name)

    return __getattr__
