"""Loader fuzzing by structured mutation of valid scenarios (hypothesis).

Whatever is dropped, retyped, stretched or nested, `parse_scenario` either accepts the
document or raises `ScenarioError` whose every problem names a key path. No other
exception may escape.
"""

from __future__ import annotations

import copy
import math
import tomllib
from typing import Any

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from pathfollow.model.scenario import Scenario, ScenarioError, bundled_scenarios, parse_scenario

BASES = [tomllib.loads(p.read_text()) for p in bundled_scenarios()]

weird = st.one_of(
    st.none(),
    st.booleans(),
    st.integers(-(10**30), 10**30),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e308, -1e308, 5e-324, 0.0, -0.0]),
    st.floats(allow_nan=True, allow_infinity=True),
    st.text(max_size=20),
    st.text(alphabet="éß中😀\u0000\u202e", max_size=8),
    st.lists(st.floats(-1e3, 1e3), max_size=5),
    st.just([[1.0, 2.0] for _ in range(1000)]),  # a huge array (no aliased rows: a
    # replace inside an aliased row would change all 1000 and nest exponentially)
    st.recursive(
        st.integers(0, 3),
        lambda inner: st.dictionaries(st.text(max_size=3), inner, max_size=2),
        max_leaves=40,
    ),
    st.just(_deep := {"a": {"b": {"c": {"d": {"e": {"f": [[[[[1]]]]]}}}}}}),
)


def paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    out = [prefix] if prefix else []
    if isinstance(node, dict):
        for k, v in node.items():
            out += paths(v, (*prefix, k))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            out += paths(v, (*prefix, i))
    return out


def mutate(doc: dict[str, Any], path: tuple[Any, ...], action: str, value: Any) -> None:
    parent: Any = doc
    for part in path[:-1]:
        parent = parent[part]
    last = path[-1]
    if action == "drop":
        del parent[last]
    elif action == "replace":
        parent[last] = value
    elif action == "wrap":
        parent[last] = [parent[last]]
    elif action == "add" and isinstance(parent, dict):
        parent[f"{last}_extra"] = value


@settings(
    max_examples=300,
    deadline=None,
    database=None,
    derandomize=True,
    suppress_health_check=[HealthCheck.too_slow],
)
@given(
    base=st.sampled_from(range(len(BASES))),
    picks=st.lists(
        st.tuples(
            st.integers(0, 10**6), st.sampled_from(["drop", "replace", "wrap", "add"]), weird
        ),
        min_size=1,
        max_size=4,
    ),
)
def test_mutated_scenarios_fail_cleanly(base: int, picks: list[tuple[int, str, Any]]) -> None:
    doc = copy.deepcopy(BASES[base])
    for index, action, value in picks:
        candidates = paths(doc)
        if not candidates:
            break
        mutate(doc, candidates[index % len(candidates)], action, copy.deepcopy(value))
    try:
        result = parse_scenario(doc, "fuzz.toml")
    except ScenarioError as exc:
        assert exc.problems
        for problem in exc.problems:
            assert problem.file == "fuzz.toml" and problem.key and problem.reason
            assert "\n" not in str(problem)
    else:
        assert isinstance(result, Scenario)


@given(top=st.dictionaries(st.text(max_size=8), weird, max_size=6))
def test_random_top_level_documents(top: dict[str, Any]) -> None:
    try:
        parse_scenario(top, "random.toml")
    except ScenarioError as exc:
        assert all(p.key for p in exc.problems)
