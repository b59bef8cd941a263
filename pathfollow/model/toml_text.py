"""Raw scenario tables -> TOML text (the standard library reads TOML but cannot write it).

Handles exactly what scenario files hold: tables of scalars, arrays and inline tables,
and arrays of tables (`[[walls]]`, `[[doors]]`, `[[obstacles]]`, `[[followers]]`). Floats
are written with repr, so a written file loads back to the same numbers bit for bit; an
infinite one (a door shut for good, `shut = [[5.0, inf]]`) is TOML's `inf`.
"""

from __future__ import annotations

from typing import Any


def toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)  # TOML spells the special floats as repr does: inf, -inf, nan
    if isinstance(v, str):
        return '"' + v.replace("\\", "\\\\").replace('"', '\\"').replace("\n", "\\n") + '"'
    if isinstance(v, list | tuple):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(f"cannot write {v!r} as TOML")


def to_toml(raw: dict[str, Any], header: str = "") -> str:
    """TOML text for a raw scenario: tables first, then arrays of tables."""
    lines = [f"# {line}" for line in header.splitlines()]
    for name, value in raw.items():
        if isinstance(value, dict):
            lines += ["", f"[{name}]"] + [f"{k} = {toml_value(v)}" for k, v in value.items()]
    for name, value in raw.items():
        if isinstance(value, list):
            for item in value:
                lines += ["", f"[[{name}]]"] + [f"{k} = {toml_value(v)}" for k, v in item.items()]
    return "\n".join(lines).lstrip("\n") + "\n"
