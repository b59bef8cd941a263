"""What `run` and `check` say of follow distances: the text agrees with the JSON, and
distances that do not fit together are warned of (pathfollow.model.consistency)."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from pathfollow.cli.main import main
from pathfollow.cli.summary import significant

SQUAD = """
[scenario]
name = "far_squad"
size = [36.0, 36.0]
time_limit = 6.0
mode = "{mode}"
[player]
position = [8.0, 8.0]
speed = 1.5
path = [[28.0, 8.0], [28.0, 28.0], [8.0, 28.0]]
loop = true
[[followers]]
position = [3.0, 3.0]
follow_distance = 3.0
reach_distance = 1.2
companion = false
[[followers]]
position = [3.0, 8.0]
follow_distance = 1.0
reach_distance = 4.0
[[walls]]
box = {{ center = [18.0, 18.0], size = [8.0, 8.0] }}
"""


def write(tmp_path: Path, mode: str) -> Path:
    path = tmp_path / f"squad_{mode}.toml"
    path.write_text(SQUAD.format(mode=mode))
    return path


def test_the_text_of_a_squad_run_states_the_json_figures(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    path = write(tmp_path, "follow")
    assert main(["run", str(path), "--json"]) == 0
    result = json.loads(capsys.readouterr().out)
    assert main(["run", str(path)]) == 0
    text = capsys.readouterr().out
    outcome = text.splitlines()[0]
    assert ("reached in" in outcome) == result["reached"]
    squad = re.search(r"follow \(squad\): in range ([\d.]+) %, mean distance ([\d.]+)", text)
    assert squad is not None
    assert float(squad[1]) == round(100 * result["follow_in_range"], 1)
    assert float(squad[2]) == round(result["follow_mean_distance"], 2)
    for i, member in enumerate(result["followers"]):
        line = re.search(rf"follower {i} \(pf\): (.*)", text)
        assert line is not None
        assert line[1].startswith("reached" if member["reached"] else "not reached")
        share = re.search(r"in range ([\d.]+) %", line[1])
        assert share is not None and float(share[1]) == round(100 * member["follow_in_range"], 1)


def test_check_warns_of_distances_that_do_not_fit(
    tmp_path: Path, capsys: pytest.CaptureFixture[str]
) -> None:
    follow, reach = write(tmp_path, "follow"), write(tmp_path, "reach")
    assert main(["check", str(follow), str(reach)]) == 0  # warnings, not errors
    err = capsys.readouterr().err.splitlines()
    assert err == [
        f"{follow}: followers[0].follow_distance: warning: 3 is beyond reach_distance 1.2: in "
        "follow mode the follower arrives when in range, within 4 (follow distance + 1); "
        "reach_distance applies in reach mode",
        f"{follow}: followers[1].reach_distance: warning: 4 is beyond the follower's range 2 "
        "(follow_distance 1 + 1): it counts as arrived before it is in range",
        f"{reach}: followers[0].follow_distance: warning: 3 has no effect in reach mode "
        '(scenario.mode is "reach"); it applies with --mode follow',
        f"{reach}: followers[1].follow_distance: warning: 1 has no effect in reach mode "
        '(scenario.mode is "reach"); it applies with --mode follow',
    ]
    assert main(["check", "follow_patrol", "moving"]) == 0
    assert capsys.readouterr().err == ""


def test_the_realtime_factor_keeps_three_significant_digits() -> None:
    assert [significant(x) for x in (0.41234, 6.2123, 224.4, 1530.2, 0.000123)] == [
        "0.412",
        "6.21",
        "224",
        "1530",
        "0.000123",
    ]
