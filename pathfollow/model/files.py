"""Scenario files on disk: bundled names, reading TOML, and `load_scenario`."""

from __future__ import annotations

import tomllib
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from pathfollow.base.errors import InputError as InputError
from pathfollow.base.errors import Problem as Problem
from pathfollow.base.errors import ScenarioError as ScenarioError
from pathfollow.model.loader import parse_scenario
from pathfollow.model.overrides import apply_overrides
from pathfollow.model.paths import BUNDLED_DIR
from pathfollow.model.types import Scenario

# ----------------------------------------------------------------------------- files


def resolve_scenario_path(name: str | Path) -> Path:
    """A path as given, or the name of a bundled scenario (`moving` or `moving.toml`)."""
    path = Path(name)
    if path.exists():
        return path
    stem = path.name if path.suffix == ".toml" else f"{path.name}.toml"
    bundled = BUNDLED_DIR / stem
    if path.parent == Path(".") and bundled.exists():
        return bundled
    return path


def bundled_scenarios() -> list[Path]:
    return sorted(BUNDLED_DIR.glob("*.toml"))


def read_toml(path: Path, label: str) -> dict[str, Any]:
    try:
        data = path.read_bytes()
    except FileNotFoundError:
        raise ScenarioError.single(label, "<file>", "no such file") from None
    except IsADirectoryError:
        raise ScenarioError.single(label, "<file>", "is a directory, not a scenario file") from None
    except OSError as exc:
        raise ScenarioError.single(label, "<file>", f"cannot read: {exc.strerror}") from None
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as exc:
        raise ScenarioError.single(label, "<toml>", f"not UTF-8 text (byte {exc.start})") from None
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as exc:
        raise ScenarioError.single(label, "<toml>", f"invalid TOML: {exc}") from None
    except RecursionError:
        raise ScenarioError.single(label, "<toml>", "invalid TOML: nested too deeply") from None


def load_scenario(path: str | Path, overrides: Sequence[str] = ()) -> Scenario:
    """Read, override (`KEY=VALUE` dotted paths) and validate a scenario file."""
    resolved = resolve_scenario_path(path)
    label = str(path)
    raw = read_toml(resolved, label)
    apply_overrides(raw, overrides, label)
    return parse_scenario(raw, label)
