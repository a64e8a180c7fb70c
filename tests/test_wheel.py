"""The installed dsmc is the stable-ABI wheel (one wheel for every CPython >= 3.10), and under
tests/run_all.sh (DSMC_EXPECT_WHEEL=1) it was installed from the manylinux wheel built once, with
no cargo on PATH."""

from __future__ import annotations

import json
import os
import sys
from importlib import metadata
from pathlib import Path

import pytest

import dsmc

UNDER_RUN_ALL = os.environ.get("DSMC_EXPECT_WHEEL") == "1"


def installed() -> metadata.Distribution:
    try:
        return metadata.distribution("dsmc")
    except metadata.PackageNotFoundError:
        pytest.skip("dsmc is not installed (only on PYTHONPATH)")


def test_the_installed_package_is_an_abi3_wheel():
    lines = installed().read_text("WHEEL").splitlines()
    tags = [line.split(":", 1)[1].strip() for line in lines if line.startswith("Tag:")]
    assert tags and all(tag.startswith("cp310-abi3-") for tag in tags), tags
    extension = [f.name for f in installed().files if f.name.startswith("_dsmc") and f.suffix in (".so", ".pyd")]
    assert extension in (["_dsmc.abi3.so"], ["_dsmc.pyd"]), extension


@pytest.mark.skipif(not UNDER_RUN_ALL, reason="run_all.sh installs the wheel and sets DSMC_EXPECT_WHEEL=1")
def test_run_all_installed_the_wheel_without_cargo():
    marker = dict(
        line.split("=", 1) for line in (Path(sys.prefix) / "dsmc-installed-without-cargo").read_text().split()
    )
    assert marker["cargo"] == "none" and "-abi3-" in marker["wheel"], marker
    # Built with zig against glibc 2.17 (run_all.sh, which also has auditwheel accept it): a wheel
    # for any x86-64 Linux of the last decade, not only for this machine's glibc.
    tags = [line.split(":", 1)[1].strip() for line in installed().read_text("WHEEL").splitlines() if line.startswith("Tag:")]
    assert "cp310-abi3-manylinux_2_17_x86_64" in tags and "cp310-abi3-manylinux2014_x86_64" in tags, tags
    assert "manylinux_2_17_x86_64" in marker["wheel"], marker
    direct = json.loads(installed().read_text("direct_url.json"))
    assert "archive_info" in direct and direct["url"].endswith("/" + marker["wheel"]), direct
    # The module imported is the installed one, not a build lying in the source tree.
    assert Path(dsmc._dsmc.__file__).is_relative_to(Path(sys.prefix)), dsmc._dsmc.__file__
