"""fishmj as an installable package: every module folder is in the wheel, data is package data.

The wheel itself is built, installed and run outside the checkout by scripts/check_wheel.sh
(.ci/run); these are the fast checks behind it.
"""

from __future__ import annotations

import re
import sys
from pathlib import Path

from fishmj.resources import data_path

if sys.version_info >= (3, 11):
    import tomllib
else:  # pragma: no cover
    import tomli as tomllib

ROOT = Path(__file__).resolve().parents[1]
SETUPTOOLS = tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["setuptools"]


def test_every_module_folder_is_a_listed_package():
    folders = {
        ".".join(p.parent.relative_to(ROOT).parts)
        for p in (ROOT / "fishmj").rglob("*.py")
        if "__pycache__" not in p.parts
    }
    assert folders <= set(SETUPTOOLS["packages"])


def test_data_folders_are_the_checkouts_in_the_editable_install():
    for folder, probe in (
        ("models", "scene.xml"),
        ("models", "pool.xml"),
        ("tasks", "square.json"),
        ("policies", "leader_np5.npz"),
    ):
        assert data_path(folder, probe).is_file()
        assert data_path(folder) == ROOT / SETUPTOOLS["package-dir"][f"fishmj.{folder}"]


def test_package_data_globs_cover_every_data_file():
    for package, folder in SETUPTOOLS["package-dir"].items():
        globs = SETUPTOOLS["package-data"][package]
        files = [
            p.relative_to(ROOT / folder)
            for p in (ROOT / folder).rglob("*")
            if p.is_file() and p.suffix != ".py" and "__pycache__" not in p.parts
        ]
        missing = [
            f
            for f in files
            if not any(f.match(g) and len(f.parts) == len(Path(g).parts) for g in globs)
        ]
        assert not missing, f"{package}: not shipped {missing}"


def test_no_module_finds_data_relative_to_the_repository():
    offenders = [
        str(p.relative_to(ROOT))
        for p in (ROOT / "fishmj").rglob("*.py")
        if re.search(r"__file__\)\.resolve\(\)\.parents\[", p.read_text())
    ]
    assert not offenders
