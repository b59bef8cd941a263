"""The scenario file format is declared once: every field of the format's dataclasses is
a key of a table of `model/schema.py` (or says what fills it instead), every key of a
table is a field that declares it, and every declared default keeps its own limits."""

from __future__ import annotations

import dataclasses
import inspect

import pytest

from pathfollow.model import types
from pathfollow.model.keys import SPEC, TABLE
from pathfollow.model.reader import Reader
from pathfollow.model.schema import ELSEWHERE, TABLES, Key, shown

KEYS = [key for table in TABLES.values() for key in table.keys]
FORMAT_TYPES = [
    cls
    for _, cls in inspect.getmembers(types, inspect.isclass)
    if dataclasses.is_dataclass(cls) and cls.__module__ == types.__name__
]


def test_the_format_types_are_every_dataclass_of_the_model() -> None:
    assert {c.__name__ for c in FORMAT_TYPES} >= {"Scenario", "Follower", "Expect", "Vary"}


@pytest.mark.parametrize("cls", FORMAT_TYPES, ids=lambda c: c.__name__)
def test_every_field_is_a_key_or_says_what_fills_it(cls: type) -> None:
    filled = {k.field for k in KEYS if k.owner is cls and k.field}
    for f in dataclasses.fields(cls):
        if (cls, f.name) in ELSEWHERE:
            assert SPEC not in f.metadata, f"{cls.__name__}.{f.name} is a key and filled elsewhere"
            assert f.name not in filled
        else:
            assert SPEC in f.metadata, f"{cls.__name__}.{f.name} declares no key (keys.spec)"
            assert f.name in filled, f"{cls.__name__}.{f.name} is in no table of schema.TABLES"


def test_every_other_filling_names_a_real_field() -> None:
    for cls, name in ELSEWHERE:
        assert name in {f.name for f in dataclasses.fields(cls)}, (cls, name)


@pytest.mark.parametrize("key", KEYS, ids=lambda k: f"{k.owner.__name__}.{k.field or k.name}")
def test_every_key_is_its_fields_declaration(key: Key) -> None:
    if key.spec.kind is TABLE:  # a shape table fills its whole owner
        assert key.shape and not key.field
        return
    f = next(f for f in dataclasses.fields(key.owner) if f.name == key.field)
    assert f.metadata[SPEC] is key.spec
    assert key.default is f.default
    assert key.spec.meaning and key.spec.meaning == key.spec.meaning.strip()
    assert shown(key.spec.meaning) and isinstance(shown(key.spec.absent), str)  # known {names}


@pytest.mark.parametrize("key", KEYS, ids=lambda k: f"{k.owner.__name__}.{k.field or k.name}")
def test_a_default_keeps_its_own_limits(key: Key) -> None:
    """The value a file gets by leaving a key out is one it could have written."""
    if key.default is dataclasses.MISSING or key.default is None or key.spec.absent:
        return
    r = Reader("defaults.toml")
    value = list(key.default) if isinstance(key.default, tuple) else key.default
    read = key.spec.kind.read(r, value, key.name)
    assert not r.problems, r.problems
    converted = key.spec.convert(read) if key.spec.convert else read
    assert converted == key.default


def test_a_table_names_each_key_once() -> None:
    for table in TABLES.values():
        assert len(set(table.names())) == len(table.names()), table.path
