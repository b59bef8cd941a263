"""`--set KEY=VALUE` overrides by dotted key path, applied to the raw TOML document
before validation, so an override is validated like the file."""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from typing import Any

from pathfollow.base.errors import InputError as InputError
from pathfollow.base.errors import Problem as Problem
from pathfollow.base.errors import ScenarioError as ScenarioError

# ----------------------------------------------------------------------------- --set


def _parse_key_path(key: str) -> list[str | int] | None:
    parts: list[str | int] = []
    for token in key.split("."):
        name, _, rest = token.partition("[")
        if not name:
            return None
        parts.append(name)
        while rest:
            index, sep, rest = rest.partition("]")
            if not sep or not index.isdigit() or (rest and not rest.startswith("[")):
                return None
            parts.append(int(index))
            rest = rest[1:]
    return parts or None


def _parse_value(text: str) -> Any:
    """A TOML value (`4`, `true`, `[1, 2]`, `"x"`); anything else is taken as a string."""
    try:
        return tomllib.loads(f"v = {text}")["v"]
    except (tomllib.TOMLDecodeError, RecursionError):
        return text


def apply_overrides(raw: dict[str, Any], overrides: Sequence[str], label: str) -> None:
    """Apply `--set KEY=VALUE` overrides in place; the result is validated like the file."""
    for item in overrides:
        key, sep, value_text = item.partition("=")
        key = key.strip()
        parts = _parse_key_path(key) if sep else None
        if parts is None:
            raise ScenarioError.single(
                label, key or item, f"--set expects KEY=VALUE with a dotted key, got {item!r}"
            )
        node: Any = raw
        for depth, part in enumerate(parts[:-1]):
            nxt = parts[depth + 1]
            if isinstance(part, int):
                if not isinstance(node, list) or part >= len(node):
                    raise ScenarioError.single(label, key, f"--set: index {part} is out of range")
                node = node[part]
            else:
                if not isinstance(node, dict):
                    raise ScenarioError.single(label, key, f"--set: {part!r} is not inside a table")
                node = node.setdefault(part, [] if isinstance(nxt, int) else {})
        last = parts[-1]
        value = _parse_value(value_text.strip())
        if isinstance(last, int):
            if not isinstance(node, list) or last >= len(node):
                raise ScenarioError.single(label, key, f"--set: index {last} is out of range")
            node[last] = value
        elif isinstance(node, dict):
            node[last] = value
        else:
            raise ScenarioError.single(label, key, "--set: the key does not name a table entry")
