"""The figures docs/*.md quotes from the studies are the ones the studies write now.

A figure a script can check carries a marker right after it (and its unit), invisible once rendered:

    max |e| is 4.2e-3 rad<!-- check: paper/summary.json max_abs_error_after_T_plus_1s -->
    an 11.8 %<!-- check: setpoint/setpoint.json naive.overshoot x100 --> overshoot

``paper`` is the study (``python -m dsmc paper``, run here once with its defaults, as the docs
quote them), ``summary.json`` the file it writes, the key a dotted path into the JSON (a number for
a list's index), and ``xN`` an optional factor (a fraction quoted in %). The quoted number must be
the JSON value rounded to as many significant digits as are quoted, so a change that moves a
figure fails here until the docs say the new one. Only quick studies can be checked this way
(QUICK_STUDIES: seconds each); the others' figures stand beside the command that regenerates them.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
from decimal import Decimal
from pathlib import Path

import pytest

from conftest import REPO

DOCS = sorted((REPO / "docs").glob("*.md"))

#: The studies whose results the markers may name: each takes a few seconds with its defaults.
QUICK_STUDIES = ("paper", "arm", "setpoint", "compare")

MARKER = re.compile(r"<!-- check: (?P<study>\w+)/(?P<file>[\w.]+) (?P<key>[\w.]+)(?: x(?P<factor>\d+))? -->")
# 4.2e-3, 7.13, 44, 3,608.2 or 3 750 (groups of thousands), -0.5.
NUMBER = re.compile(r"-?(?:\d{1,3}(?:[ ,]\d{3})+|\d+)(?:\.\d+)?(?:e[-+]?\d+)?")


def quoted_figures(text: str) -> list[tuple[str, re.Match]]:
    """(the number quoted just before it, the marker) for every marker of a Markdown text."""
    found = []
    for marker in MARKER.finditer(text):
        before = text[max(0, marker.start() - 40) : marker.start()]
        before = before[before.rfind("-->") + 3 :] if "-->" in before else before  # not the previous marker's
        numbers = NUMBER.findall(before)
        assert numbers, f"no number before {marker.group(0)}"
        found.append((numbers[-1], marker))
    return found


def significant_digits(quoted: str) -> int:
    """The significant digits a quoted figure states: 2 for 4.2e-3 and 2.0e-3, 3 for 3 750."""
    mantissa = re.split(r"e", quoted.replace(",", "").replace(" ", "").lstrip("-"))[0]
    digits = mantissa.replace(".", "").lstrip("0")
    return len(digits if "." in mantissa else digits.rstrip("0")) or 1


def as_quoted(value: float, quoted: str) -> Decimal:
    """``value`` rounded as the docs round it: to the quoted number's significant digits."""
    return Decimal(f"{value:.{significant_digits(quoted)}g}")


def lookup(data, key: str):
    for part in key.split("."):
        data = data[int(part)] if isinstance(data, list) else data[part]
    return data


@pytest.fixture(scope="session")
def results(tmp_path_factory) -> dict[str, Path]:
    """The output directory of each quick study, run once with its defaults."""
    out = tmp_path_factory.mktemp("studies")
    for study in QUICK_STUDIES:
        subprocess.run([sys.executable, "-m", "dsmc", study, "--out", str(out / study)], check=True,
                       capture_output=True, timeout=300)
    return {study: out / study for study in QUICK_STUDIES}


def test_the_parsers_read_what_the_docs_write():
    text = "is 4.2e-3 rad<!-- check: paper/summary.json a.b -->, 3 750 N<!-- check: compare/x.json c.0 x100 -->"
    (first, m1), (second, m2) = quoted_figures(text)
    assert (first, m1["study"], m1["file"], m1["key"], m1["factor"]) == ("4.2e-3", "paper", "summary.json", "a.b", None)
    assert (second, m2["key"], m2["factor"]) == ("3 750", "c.0", "100")
    assert [significant_digits(q) for q in ("4.2e-3", "2.0e-3", "3 750", "0.13", "44", "3,608.2", "0.086")] == [2, 2, 3, 2, 2, 5, 2]
    assert as_quoted(3745.79, "3 750") == Decimal("3750") and as_quoted(0.0020133, "2.0e-3") == Decimal("0.0020")
    assert as_quoted(0.0012643 * 100, "0.13") == Decimal("0.13") and as_quoted(0.0012643 * 100, "0.12") != Decimal("0.12")
    assert lookup({"a": [1.0, {"b": 2.0}]}, "a.1.b") == 2.0


def test_the_docs_mark_figures_of_every_quick_study():
    studies = {m["study"] for path in DOCS for _, m in quoted_figures(path.read_text())}
    assert studies == set(QUICK_STUDIES), studies


@pytest.mark.parametrize("path", [p for p in DOCS if MARKER.search(p.read_text())], ids=lambda p: p.name)
def test_marked_figures_are_what_the_studies_write(path, results):
    figures = quoted_figures(path.read_text())
    stale = []
    for quoted, marker in figures:
        assert marker["study"] in results, f"{marker.group(0)}: not a quick study ({', '.join(QUICK_STUDIES)})"
        data = json.loads((results[marker["study"]] / marker["file"]).read_text())
        value = float(lookup(data, marker["key"])) * int(marker["factor"] or 1)
        if as_quoted(value, quoted) != Decimal(quoted.replace(",", "").replace(" ", "")):
            stale.append(f"{quoted} is now {as_quoted(value, quoted)} ({value!r}): {marker.group(0)}")
    assert not stale, f"{path.name} quotes stale figures:\n" + "\n".join(stale)
