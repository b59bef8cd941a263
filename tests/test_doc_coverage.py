"""Every fenced code block on every page of the site (docs/**/*.md, the pages mkdocs.yml
builds) is run or checked by a test. The rule, by kind of block:

- **In a generated region** (`<!-- generated: KIND ... -->` ... `<!-- end generated -->`,
  as the block of an `output` or `synopsis` region): tools/docs_generate.py writes it
  from the software (an `output` region's `$ ` commands run for real), and
  tests/test_docs_generated.py fails while it is stale. The tool regenerates the first
  fenced block of a region only, so a region holds exactly one.
- **A doc-file** (`<!-- doc-file: PATH -->` on the line before it): a file that the
  page's commands read. A `$ ` command of a later `output` region on the same page must
  name it (else nothing reads it), and a `.toml` one passes `pathfollow check`
  (tests/test_docs_generated.py).
- **```python**: one of the blocks tests/test_doc_blocks.py runs (a block it cannot
  find, say one indented inside a list, is not covered); a block needing a library that
  pathfollow does not install is skipped there by a `<!-- doc-test: skip (needs ...) -->`
  marker, which names it.
- **```toml**, not a doc-file: a fragment of a scenario file. Here its top-level tables
  replace the same tables of the page's last `.toml` doc-file before it (`[follower]`
  and `[[followers]]` replace each other), or of a minimal scenario when there is none,
  and the result must load.
- **```sh** (or `bash`, `shell`): commands for a reader to type. Each line that is not
  blank or a comment, less a trailing `# comment`, must be one of COMMANDS, each of
  which names the test that checks what the command does; that test must exist.
- **```text**: not code (a diagram, a layout tree), and run by nothing. It may hold no
  `$ ` line: a command shown with its output belongs in a generated region.

Any other block fails: one with no language outside a generated region or doc-file,
or with another language. Give it one of these kinds.
"""

from __future__ import annotations

import importlib.util
import re
import sys
import tomllib
from dataclasses import dataclass
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest
from test_doc_blocks import BLOCKS

from pathfollow.model.scenario import parse_scenario

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
SITE_PAGES = sorted(DOCS.rglob("*.md"))
SHELL = {"sh", "bash", "shell"}
# The commands the docs' ```sh blocks may give, each with the test that checks its effect.
MAKE_TESTS = "tests/test_make.py::"
COMMANDS = {
    "make demo": MAKE_TESTS + "test_make_demo_writes_the_follow_patrol_gif",
    "make test": MAKE_TESTS + "test_make_test_runs_this_suite",
    "make docs": MAKE_TESTS + "test_make_docs_builds_the_site_strictly",
    ". .venv/bin/activate": MAKE_TESTS + "test_activating_the_venv_puts_pathfollow_on_the_path",
    "python examples/pygame_companions.py": "tests/test_game_examples.py::"
    "test_companions_game_draws_headless",
    "python examples/pymunk_sweeper.py": "tests/test_game_examples.py::"
    "test_sweeper_companions_arrive_without_sinking",
}
MINIMAL = {  # the scenario a fragment completes when its page gives no scenario file
    "scenario": {"name": "fragment", "size": [40.0, 40.0]},
    "player": {"position": [35.0, 35.0]},
    "follower": {"position": [5.0, 5.0]},
}
OPEN = re.compile(r"^(?P<indent>\s*)(?P<fence>`{3,}|~{3,})(?P<info>.*)$")


def _tool() -> ModuleType:
    """tools/docs_generate.py, for its own patterns of regions and doc-files."""
    spec = importlib.util.spec_from_file_location("docs_generate", ROOT / "tools/docs_generate.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules.setdefault(spec.name, module)  # its dataclasses look their module up
    spec.loader.exec_module(module)
    return module


TOOL = _tool()


@dataclass(frozen=True)
class Fence:
    """One fenced block: where it starts (offset, 1-based line), its info word, its text."""

    start: int
    line: int
    indent: str
    language: str
    text: str


def fences(text: str) -> list[Fence]:
    """Every fenced block of a Markdown text, indented ones (inside a list) too."""
    found, lines, offset, i = [], text.splitlines(keepends=True), 0, 0
    starts = []
    for line in lines:
        starts.append(offset)
        offset += len(line)
    while i < len(lines):
        opened = OPEN.match(lines[i].rstrip("\n"))
        if opened is None:
            i += 1
            continue
        fence = opened["fence"]
        close = re.compile(rf"^\s*{re.escape(fence[0])}{{{len(fence)},}}\s*$")
        j = i + 1
        while j < len(lines) and not close.match(lines[j].rstrip("\n")):
            j += 1
        words = opened["info"].split()
        body = "".join(lines[i + 1 : j])
        found.append(Fence(starts[i], i + 1, opened["indent"], words[0] if words else "", body))
        i = j + 1
    return found


def _commands(body: str) -> list[str]:
    return [line[2:] for line in body.splitlines() if line.startswith("$ ")]


def shell_commands(body: str) -> list[str]:
    """The commands of a ```sh block: each line, less blanks, comments and `# ...` tails."""
    lines = (re.sub(r"\s+#.*$", "", line).strip() for line in body.splitlines())
    return [line for line in lines if line and not line.startswith("#")]


def load_fragment(fragment: str, base: dict[str, Any], label: str) -> None:
    raw = dict(base)
    tables = tomllib.loads(fragment)
    if {"follower", "followers"} & tables.keys():
        raw.pop("follower", None)
        raw.pop("followers", None)
    raw.update(tables)
    parse_scenario(raw, label)


def uncovered(page: Path, text: str, python_run: set[int]) -> list[str]:
    """Each block of the page that no test covers, as `PAGE:LINE: why`; `python_run`
    holds the lines of the page's python blocks that tests/test_doc_blocks.py runs."""
    regions = [m for m in TOOL.REGION.finditer(text)]
    files = {m.start(): m for m in TOOL.DOC_FILE.finditer(text)}
    problems = []
    last_scenario: dict[str, Any] | None = None
    for fence in fences(text):
        where = f"{page.name}:{fence.line}"
        region = next((r for r in regions if r.start("body") <= fence.start < r.end()), None)
        doc_file = next((m for s, m in files.items() if s < fence.start < m.end()), None)
        if region is not None:
            if len(fences(region["body"])) != 1:
                problems.append(f"{where}: a generated region holds more than one block")
            continue
        if doc_file is not None:
            name = doc_file["path"]
            later = [
                command
                for r in regions
                if r.start() > fence.start and r["spec"].split()[0] == "output"
                for command in _commands(r["body"])
            ]
            if not any(name in command for command in later):
                problems.append(f"{where}: doc-file {name} is read by no later `$ ` command")
            if name.endswith(".toml"):
                last_scenario = tomllib.loads(doc_file["text"])
            continue
        if fence.language == "python":
            if fence.line not in python_run:
                problems.append(f"{where}: a python block tests/test_doc_blocks.py does not run")
        elif fence.language == "toml":
            try:
                load_fragment(fence.text, last_scenario or MINIMAL, where)
            except Exception as exc:  # a TOML error or a ScenarioError, said as it is
                problems.append(f"{where}: a scenario fragment that does not load: {exc}")
        elif fence.language in SHELL:
            for command in shell_commands(fence.text):
                if command not in COMMANDS:
                    problems.append(f"{where}: `{command}` is no command a test checks (COMMANDS)")
        elif fence.language == "text":
            if _commands(fence.text):
                problems.append(f"{where}: a text block with a `$ ` command line")
        else:
            kind = f"```{fence.language}" if fence.language else "a block with no language"
            problems.append(f"{where}: {kind} is no kind a test covers")
    return problems


def python_lines(page: Path) -> set[int]:
    return {block.line for block in BLOCKS if block.page == page}


@pytest.mark.parametrize("page", SITE_PAGES, ids=[str(p.relative_to(DOCS)) for p in SITE_PAGES])
def test_every_block_of_the_page_is_covered(page: Path) -> None:
    problems = uncovered(page, page.read_text(encoding="utf-8"), python_lines(page))
    assert not problems, "\n".join(problems)


def test_the_site_has_blocks_of_every_kind() -> None:
    kinds = {
        "generated"
        if any(r.start() < f.start < r.end() for r in TOOL.REGION.finditer(t))
        else f.language
        for page in SITE_PAGES
        for t in [page.read_text(encoding="utf-8")]
        for f in fences(t)
    }
    assert {"generated", "python", "toml", "sh", "text"} <= kinds, kinds


@pytest.mark.parametrize("command", sorted(COMMANDS))
def test_each_allowed_command_names_a_test_that_exists(command: str) -> None:
    path, name = COMMANDS[command].split("::")
    assert re.search(rf"^def {name}\(", (ROOT / path).read_text(encoding="utf-8"), re.M), (
        f"{command!r}: no test {COMMANDS[command]}"
    )


PAGE = """# A page

```
a block with no language
```

```yaml
key: value
```

```sh
make demo   # fine
rm -rf out
```

```text
$ pathfollow run moving
moving / pf / seed 0: reached
```

- an item

  ```python
  print("indented: test_doc_blocks.py does not find it")
  ```

<!-- doc-file: unused.toml -->
```toml
[scenario]
name = "u"
size = [40.0, 40.0]
[player]
position = [35.0, 35.0]
[follower]
position = [5.0, 5.0]
```

```toml
[[followers]]
position = [5.0, 5.0]
[[followers]]
position = [5.0, 5.0]
```

<!-- generated: output -->
```
$ pathfollow list
```

```
$ an extra block the tool would not regenerate
```
<!-- end generated -->
"""


def test_each_kind_of_uncovered_block_is_named(tmp_path: Path) -> None:
    page = tmp_path / "page.md"
    problems = uncovered(page, PAGE, python_run=set())
    reasons = [p.split(": ", 1)[1] for p in problems]
    assert reasons == [
        "a block with no language is no kind a test covers",
        "```yaml is no kind a test covers",
        "`rm -rf out` is no command a test checks (COMMANDS)",
        "a text block with a `$ ` command line",
        "a python block tests/test_doc_blocks.py does not run",
        "doc-file unused.toml is read by no later `$ ` command",
        reasons[6],  # two followers on one spot: the loader's own message
        "a generated region holds more than one block",
        "a generated region holds more than one block",
    ], problems
    assert reasons[6].startswith("a scenario fragment that does not load:"), reasons[6]
    assert problems[4].startswith("page.md:23:"), problems[4]  # the indented block's line


def test_a_fragment_replaces_the_tables_of_the_page_scenario() -> None:
    fragment = "[[followers]]\nposition = [4.0, 4.0]\n\n[[followers]]\nposition = [4.0, 6.0]\n"
    load_fragment(fragment, MINIMAL, "t")  # [follower] gives way to [[followers]]
    with pytest.raises(Exception, match="max_speed"):
        load_fragment("[follower]\nposition = [5.0, 5.0]\nmax_speed = -1.0\n", MINIMAL, "t")
