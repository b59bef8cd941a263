"""The example that learns (examples/behaviour_cloning.py) runs end to end at tiny size."""

from __future__ import annotations

import importlib.util
from pathlib import Path

import pytest

pytest.importorskip("gymnasium")

EXAMPLE = Path(__file__).resolve().parent.parent / "examples" / "behaviour_cloning.py"


def test_behaviour_cloning_trains_and_evaluates_beside_pf_and_direct(
    capsys: pytest.CaptureFixture[str],
) -> None:
    spec = importlib.util.spec_from_file_location("behaviour_cloning", EXAMPLE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    rows = module.main(["--train", "2", "--test", "2", "--epochs", "30", "--seconds", "25"])
    names = [r[0] for r in rows]
    assert names == ["pf (the expert)", "behaviour cloning", "direct"]
    pf_rate, pf_ratio = rows[0][1], rows[0][2]
    assert pf_rate == 1.0 and 1.0 <= pf_ratio < 1.2  # the expert reaches near the bound
    assert all(0.0 <= r[1] <= 1.0 for r in rows)
    out = capsys.readouterr().out
    assert "| behaviour cloning |" in out and "expert steps from 2 worlds" in out
