"""Every bundled scenario under every controller produces the values it produced when
the digests were recorded (pathfollow/testing/golden.py): refactoring and speed work
keep every trace bit-identical; a deliberate change of behaviour records the digests
again with `python tools/trace_digests.py --write`, in its own commit."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from pathfollow.agents.controllers import controller_names
from pathfollow.model.files import bundled_scenarios
from pathfollow.testing.golden import golden_scenario, trace_digest

GOLDEN: dict[str, str] = json.loads(
    (Path(__file__).parent / "golden" / "trace_digests.json").read_text(encoding="utf-8")
)


def test_the_digests_cover_every_bundled_scenario_and_controller() -> None:
    names = {path.stem for path in bundled_scenarios()}
    recorded = {key.split("/")[0] for key in GOLDEN}
    assert recorded == names
    controllers = {key.split("/")[1] for key in GOLDEN}
    assert set(controller_names()) <= controllers


@pytest.mark.parametrize("path", bundled_scenarios(), ids=lambda p: p.stem)
def test_every_trace_is_as_recorded(path: Path) -> None:
    scenario = golden_scenario(path)
    changed = []
    for name in controller_names():
        key = f"{scenario.name}/{name}"
        if trace_digest(scenario, name) != GOLDEN[key]:
            changed.append(key)
    assert not changed, (
        f"trace values changed: {changed}; a deliberate change of behaviour records them "
        "with `python tools/trace_digests.py --write`"
    )
