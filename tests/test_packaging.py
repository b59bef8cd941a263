"""Packaging: `pip install -e .` (what `make install` runs) builds without a warning."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
PYPROJECT = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))
WARNING = re.compile(r"\b[A-Z]\w*Warning\b")  # a warnings category: BuildBackendWarning, ...


def test_the_licence_is_an_spdx_expression_setuptools_can_read() -> None:
    assert PYPROJECT["project"]["license"] == "MIT"
    assert PYPROJECT["build-system"]["requires"] == ["setuptools>=77"]


def test_an_editable_install_prints_no_warning(tmp_path: Path) -> None:
    # Installs into a prefix of its own (and never touches this environment's copy).
    install = ["install", "--no-deps", "--ignore-installed", "--prefix", str(tmp_path / "prefix")]
    done = subprocess.run(
        [sys.executable, "-m", "pip", *install, "-e", str(ROOT)],
        capture_output=True,
        text=True,
        timeout=300,
        check=False,
    )
    output = done.stdout + done.stderr
    if done.returncode != 0 and "satisfies the requirement setuptools" in output:
        pytest.skip("pip cannot fetch setuptools for the build (no package index)")
    assert done.returncode == 0, output
    assert not WARNING.findall(output), output
