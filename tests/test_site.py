"""The documentation site (mkdocs.yml, `make docs`) builds with no warning, every page of
docs/ is on it and in its nav, its lists and tables render as on GitHub, and the API
reference (docs/api.md) has an entry for every name `pathfollow` exports.

The build runs as `make docs` runs it (`mkdocs build --strict`), into a temporary site
directory; strict mode fails it on any warning, and the test fails on a warning line
besides, so a link to a page or anchor that does not exist, a page left out of the nav
or a docstring mkdocstrings cannot render all fail `make test`.
"""

from __future__ import annotations

import html
import importlib
import os
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

import pathfollow

ROOT = Path(__file__).resolve().parent.parent
DOCS = ROOT / "docs"
SITE_PAGES = sorted(DOCS.rglob("*.md"))
API = DOCS / "api.md"
DIRECTIVE = re.compile(r"^::: (\S+)", re.M)
ENV = {
    **{k: v for k, v in os.environ.items() if not k.startswith("PATHFOLLOW_")},
    "NO_MKDOCS_2_WARNING": "1",  # Material's end-of-life banner, not a warning of the build
}


def build(config: Path, site: Path) -> subprocess.CompletedProcess[str]:
    return subprocess.run(
        [sys.executable, "-m", "mkdocs", "build", "--strict", "-f", str(config), "-d", str(site)],
        cwd=ROOT,
        env=ENV,
        capture_output=True,
        text=True,
        timeout=300,
    )


def article(page: Path) -> str:
    text = page.read_text(encoding="utf-8")
    return text[text.index("<article") : text.index("</article>")]


def unrendered(fragment: str) -> list[str]:
    """Lines of a paragraph that Markdown should have made a list item or a table row."""
    found = []
    for paragraph in re.findall(r"<p>(.*?)</p>", fragment, re.S):
        for line in html.unescape(re.sub(r"<[^>]+>", "", paragraph)).splitlines():
            if re.match(r"\s*([-*+] |\d+\. |\|.*\|\s*$)", line):
                found.append(line.strip())
    return found


def test_the_site_builds_strictly_and_renders_every_page(tmp_path: Path) -> None:
    site = tmp_path / "site"
    done = build(ROOT / "mkdocs.yml", site)
    log = done.stdout + done.stderr
    assert done.returncode == 0, log
    warnings = [line for line in log.splitlines() if "WARNING" in line]
    assert not warnings, "\n".join(warnings)
    for page in SITE_PAGES:
        relative = page.relative_to(DOCS).with_suffix("")
        built = site / ("index.html" if relative.name == "index" else relative / "index.html")
        assert built.exists(), f"{page.relative_to(ROOT)} is not on the site"
        body = article(built)
        assert "```" not in body, f"{built}: a fence was not closed or not parsed"
        bad = unrendered(body)
        assert not bad, f"{page.relative_to(ROOT)}: not rendered as a list or table: {bad}"
    api = article(site / "api" / "index.html")
    for target in DIRECTIVE.findall(API.read_text(encoding="utf-8")):
        assert f'id="{target}"' in api, f"docs/api.md: `::: {target}` rendered no entry"
    assert "doc-signature" in api  # mkdocstrings rendered the signatures
    keys = article(site / "format" / "index.html")
    assert "<table>" in keys and "<code>max_speed</code>" in keys  # a generated key table


def test_strict_mode_fails_on_a_broken_link_and_a_page_left_out(tmp_path: Path) -> None:
    docs = tmp_path / "docs"
    docs.mkdir()
    (docs / "index.md").write_text("# Home\n\n[gone](gone.md)\n", encoding="utf-8")
    (docs / "orphan.md").write_text("# Orphan\n", encoding="utf-8")
    config = tmp_path / "mkdocs.yml"
    config.write_text(  # the real configuration, with these pages and no API pages
        f"INHERIT: {ROOT / 'mkdocs.yml'}\ndocs_dir: {docs}\nnav:\n  - index.md\n"
        "plugins:\n  - search\n",
        encoding="utf-8",
    )
    done = build(config, tmp_path / "site")
    log = done.stdout + done.stderr
    assert done.returncode == 1, log
    assert "'gone.md'" in log and "orphan.md" in log, log


def nav_pages(entries: list[Any]) -> list[str]:
    pages: list[str] = []
    for entry in entries:
        value = next(iter(entry.values())) if isinstance(entry, dict) else entry
        pages += nav_pages(value) if isinstance(value, list) else [value]
    return pages


def test_every_page_of_docs_is_in_the_nav_once() -> None:
    config = yaml.load((ROOT / "mkdocs.yml").read_text(encoding="utf-8"), Loader=yaml.BaseLoader)
    listed = nav_pages(config["nav"])
    pages = [str(p.relative_to(DOCS)) for p in SITE_PAGES]
    assert sorted(listed) == sorted(pages), (
        f"mkdocs.yml's nav: missing {sorted(set(pages) - set(listed))}, "
        f"not pages {sorted(set(listed) - set(pages))}"
    )
    assert len(set(listed)) == len(listed), listed


def resolve(target: str) -> Any:
    """The object a `::: a.b.c` directive names: the longest importable module, then
    attributes."""
    parts = target.split(".")
    for cut in range(len(parts), 0, -1):
        try:
            obj: Any = importlib.import_module(".".join(parts[:cut]))
        except ImportError:
            continue
        for name in parts[cut:]:
            obj = getattr(obj, name)
        return obj
    raise ImportError(target)


def missing_from_api(exported: list[str], targets: list[str]) -> list[str]:
    """The exported names with no directive for the same object under the same name."""
    found = {(t.rsplit(".", 1)[-1], id(resolve(t))) for t in targets}
    return [n for n in exported if (n, id(getattr(pathfollow, n))) not in found]


def test_api_md_has_an_entry_for_every_exported_name() -> None:
    targets = DIRECTIVE.findall(API.read_text(encoding="utf-8"))
    missing = missing_from_api(list(pathfollow.__all__), targets)
    assert not missing, (
        f"docs/api.md has no `::: MODULE.NAME` entry for {missing} (pathfollow.__all__): "
        "add one, naming the module that defines it"
    )


def test_an_export_without_an_entry_or_under_another_name_is_missing() -> None:
    assert missing_from_api(["Episode"], ["pathfollow.episode.runner.Episode"]) == []
    assert missing_from_api(["Episode"], ["pathfollow.episode.runner.run_episode"]) == ["Episode"]
    # ScenarioError is InputError: an entry for InputError is not one for ScenarioError
    assert missing_from_api(["ScenarioError"], ["pathfollow.base.errors.InputError"]) == [
        "ScenarioError"
    ]
    with pytest.raises(AttributeError):
        resolve("pathfollow.episode.runner.NoSuchName")
