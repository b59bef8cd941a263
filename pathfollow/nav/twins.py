"""Compiled twins of plain Python functions: one definition, run by CPython or by numba.

`twins(module, names)` compiles each named function of `module` from its own code
object with `numba.njit(cache=True)`. The twins share one namespace, a copy of the
module's, in which every named function is replaced by its twin, so a twin that calls
another calls the compiled one. The module itself is left as it is, plain Python that
imports no numba (`pathfollow.nav.octile_search`, whose CPython run is the `path`
command's light path). A twin is cached as any kernel is, beside its source (the
module's file) under the function's own name; like any kernel's, its cache entry is
renewed when that file changes, not when the names or tables passed here do.
"""

from __future__ import annotations

import types
from collections.abc import Mapping, Sequence
from types import ModuleType
from typing import Any

import numba


def twins(
    module: ModuleType, names: Sequence[str], tables: Mapping[str, Any] | None = None
) -> dict[str, Any]:
    """name -> the numba dispatcher compiled from `module`'s function of that name.
    `tables` gives module globals another container in the twins' namespace, holding
    the same values: a numpy array for a tuple, which numba indexes with a variable
    index faster."""
    namespace = dict(vars(module))
    namespace.update(tables or {})
    compiled: dict[str, Any] = {}
    for name in names:
        source = getattr(module, name)
        twin = types.FunctionType(
            source.__code__, namespace, name, source.__defaults__, source.__closure__
        )
        twin.__qualname__ = source.__qualname__
        twin.__module__ = source.__module__
        twin.__doc__ = source.__doc__
        compiled[name] = namespace[name] = numba.njit(cache=True)(twin)
    return compiled
