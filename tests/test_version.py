"""One version everywhere: the workspace's Cargo.toml, every crate of the project, the Python
package (dsmc.__version__ and the installed metadata, which maturin takes from Cargo), the C
header's DSMC_VERSION_* macros and the changelog's newest entry; and it is SemVer."""

from __future__ import annotations

import re
import tomllib
from importlib import metadata

import pytest

import dsmc
from conftest import REPO

SEMVER = re.compile(r"(0|[1-9]\d*)\.(0|[1-9]\d*)\.(0|[1-9]\d*)(?:-[0-9A-Za-z.-]+)?")


def workspace_version() -> str:
    return tomllib.loads((REPO / "Cargo.toml").read_text())["workspace"]["package"]["version"]


def test_the_workspace_version_is_semver():
    assert SEMVER.fullmatch(workspace_version()), workspace_version()


def test_every_crate_inherits_the_workspace_version():
    members = tomllib.loads((REPO / "Cargo.toml").read_text())["workspace"]["members"]
    for member in members:
        package = tomllib.loads((REPO / member / "Cargo.toml").read_text())["package"]
        assert package["version"] == {"workspace": True}, member
    # The firmware example is a workspace of its own (its target and profile), same number.
    firmware = tomllib.loads((REPO / "examples" / "cortex-m" / "Cargo.toml").read_text())["package"]
    assert firmware["version"] == workspace_version()


def test_the_python_package_takes_cargos_version():
    project = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]
    assert "version" not in project and "version" in project["dynamic"]  # maturin: Cargo's
    assert dsmc.__version__ == workspace_version()
    try:
        installed = metadata.version("dsmc")
    except metadata.PackageNotFoundError:
        pytest.skip("dsmc is not installed (only on PYTHONPATH)")
    assert installed == workspace_version()


def test_the_c_header_says_the_same_version():
    header = (REPO / "crates" / "dsmc-ffi" / "include" / "dsmc.h").read_text()
    parts = [re.search(rf"^#define DSMC_VERSION_{name} (\d+)$", header, flags=re.M) for name in ("MAJOR", "MINOR", "PATCH")]
    assert all(parts), "dsmc.h lacks a DSMC_VERSION_* macro"
    numbers = ".".join(part.group(1) for part in parts)
    assert numbers == SEMVER.fullmatch(workspace_version()).group(0).split("-")[0]


def test_the_changelog_starts_with_this_version():
    changelog = (REPO / "CHANGELOG.md").read_text()
    entries = re.findall(r"^## \[([^\]]+)\]", changelog, flags=re.M)
    assert entries and entries[0] == workspace_version(), entries
    assert all(SEMVER.fullmatch(v) for v in entries), entries
    # Keep a Changelog: newest first, each entry's link at the bottom.
    numeric = [tuple(int(p) for p in v.split("-")[0].split(".")) for v in entries]
    assert numeric == sorted(numeric, reverse=True), entries
    for version in entries:
        assert re.search(rf"^\[{re.escape(version)}\]: \S+$", changelog, flags=re.M), version
