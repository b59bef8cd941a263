"""Example output in the docs is the software's own: the generated regions of README.md
and docs/**/*.md are what tools/docs_generate.py writes now (wall-clock figures masked),
every scenario file the docs give (`<!-- doc-file: NAME.toml -->`) passes
`pathfollow check`, and the layout trees name every subpackage."""

from __future__ import annotations

import os
import re
import subprocess
import sys
from pathlib import Path

import pytest

from pathfollow.model.schema import TABLES

ROOT = Path(__file__).resolve().parent.parent
TOOL = ROOT / "tools" / "docs_generate.py"
PAGES = [ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md"))]
DOC_FILE = re.compile(r"<!-- doc-file: (\S+) -->\n```[^\n]*\n(.*?)^```", re.M | re.S)
ENV = {
    **{k: v for k, v in os.environ.items() if not k.startswith("PATHFOLLOW_")},
    "SDL_VIDEODRIVER": "dummy",
    "SDL_AUDIODRIVER": "dummy",
}


def tool(*args: str | Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, str(TOOL), *map(str, args)],
        cwd=ROOT,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=600,
    )


def test_every_generated_region_is_current() -> None:
    done = tool("--check")
    assert done.returncode == 0, (
        "stale docs: run `.venv/bin/python tools/docs_generate.py` and commit the result\n"
        + done.stderr
    )


def test_the_docs_use_every_generator() -> None:
    text = "".join(p.read_text(encoding="utf-8") for p in PAGES)
    kinds = set(re.findall(r"<!-- generated: (\S+)", text))
    assert kinds == {
        "synopsis",
        "output",
        "line",
        "json-fields",
        "plugin-items",
        "format-keys",
        "controllers",
        "pf-options",
    }


def test_format_md_shows_every_table_of_the_format_once() -> None:
    text = (ROOT / "docs" / "format.md").read_text(encoding="utf-8")
    shown = re.findall(r"<!-- generated: format-keys (\S+) -->", text)
    assert sorted(shown) == sorted(TABLES), shown


def test_a_key_table_that_drifts_from_its_declaration_is_stale(tmp_path: Path) -> None:
    page = tmp_path / "page.md"
    fresh = (
        "<!-- generated: format-keys obstacles[i].circle -->\n"
        "| key | type | default | unit | limits | meaning |\n"
        "| --- | --- | --- | --- | --- | --- |\n"
        "| `radius` | number | required | units | > 0 | the disc's radius |\n"
        "<!-- end generated -->\n"
    )
    page.write_text(fresh, encoding="utf-8")
    assert tool("--check", page).returncode == 0, tool("--check", page).stderr
    page.write_text(fresh.replace("> 0 |", ">= 0 |"), encoding="utf-8")
    stale = tool("--check", page)
    assert (
        stale.returncode == 1 and "stale region `format-keys obstacles[i].circle`" in stale.stderr
    )


PAGE = """# a page

<!-- generated: synopsis list -->
```
pathfollow list [--an-old-flag]
```
<!-- end generated -->

<!-- doc-file: note.txt -->
```
hello
```

<!-- generated: output -->
```
$ cat note.txt
goodbye
$ echo "realtime x13, decision median 0.0135 ms"
realtime x13, decision median 0.0135 ms
```
<!-- end generated -->
"""


def test_a_stale_region_is_named_and_rewritten(tmp_path: Path) -> None:
    page = tmp_path / "page.md"
    page.write_text(PAGE, encoding="utf-8")
    stale = tool("--check", page)
    assert stale.returncode == 1
    assert f"{page}:3: stale region `synopsis list`" in stale.stderr
    assert f"{page}:14: stale region `output`" in stale.stderr
    assert page.read_text(encoding="utf-8") == PAGE  # --check writes nothing
    assert tool(page).returncode == 0
    fresh = page.read_text(encoding="utf-8")
    assert "pathfollow list\n" in fresh and "--an-old-flag" not in fresh
    assert "$ cat note.txt\nhello\n$ echo" in fresh
    assert tool("--check", page).returncode == 0
    assert tool(page).returncode == 0 and page.read_text(encoding="utf-8") == fresh


def test_wall_clock_figures_do_not_make_a_region_stale(tmp_path: Path) -> None:
    page = tmp_path / "page.md"
    shown = (
        "<!-- generated: output -->\n```\n"
        '$ echo "realtime x13, decision median 0.0135 ms"\n'
        "realtime x7, decision median 0.2 ms\n```\n<!-- end generated -->\n"
    )
    page.write_text(shown, encoding="utf-8")
    assert tool("--check", page).returncode == 0
    assert tool(page).returncode == 0 and page.read_text(encoding="utf-8") == shown
    page.write_text(shown.replace("x7, decision median", "x7, decision mean"), encoding="utf-8")
    assert tool("--check", page).returncode == 1  # words are not masked, only figures


def test_a_crashing_command_stops_the_tool(tmp_path: Path) -> None:
    page = tmp_path / "page.md"
    page.write_text(
        "<!-- generated: output -->\n```\n$ echo 'pathfollow: internal error: boom'\n```\n"
        "<!-- end generated -->\n"
    )
    done = tool("--check", page)
    assert done.returncode == 1 and "crashed" in done.stderr


DOC_TOMLS = [
    (page, name, text)
    for page in PAGES
    for name, text in DOC_FILE.findall(page.read_text(encoding="utf-8"))
    if name.endswith(".toml")
]


def test_the_getting_started_scenario_is_among_the_checked_files() -> None:
    assert any(page.name == "getting-started.md" for page, _, _ in DOC_TOMLS)


@pytest.mark.parametrize(
    ("page", "name", "text"), DOC_TOMLS, ids=[f"{p.name}:{n}" for p, n, _ in DOC_TOMLS]
)
def test_a_scenario_file_in_the_docs_passes_check(
    page: Path, name: str, text: str, tmp_path: Path
) -> None:
    (tmp_path / name).write_text(text, encoding="utf-8")
    done = subprocess.run(
        [sys.executable, "-m", "pathfollow", "check", name],
        cwd=tmp_path,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=120,
    )
    if name == "broken.toml":  # the error-message example: refused, every problem named
        assert done.returncode == 2 and len(done.stderr.splitlines()) >= 3, done.stderr
    else:
        assert done.returncode == 0 and f"{name}: ok" in done.stdout, done.stderr


def _tree_packages(page: Path) -> set[str]:
    text = page.read_text(encoding="utf-8")
    tree = re.search(r"^```(?:text)?\npathfollow/\n(.*?)^```", text, re.M | re.S)
    assert tree is not None, f"{page.name} has no layout tree"
    return set(re.findall(r"^  ([a-z_]+)/", tree.group(1), re.M))


@pytest.mark.parametrize("page", ["README.md", "docs/architecture.md"])
def test_the_layout_tree_names_every_subpackage(page: str) -> None:
    packages = {p.parent.name for p in (ROOT / "pathfollow").glob("*/__init__.py")}
    listed = _tree_packages(ROOT / page) - {"scenarios"}
    assert listed == packages, f"{page}: missing {packages - listed}, extra {listed - packages}"
