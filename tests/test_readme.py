"""The README's Python example runs exactly as shown."""

from __future__ import annotations

import re
import subprocess
import sys

from conftest import REPO


def test_readme_python_example_runs():
    readme = (REPO / "README.md").read_text()
    section = readme.split("## Python\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 1
    result = subprocess.run([sys.executable, "-c", blocks[0]], capture_output=True, text=True, check=True, timeout=120)
    lines = result.stdout.splitlines()
    assert len(lines) == 2 and lines[0].startswith("max |e| for t >= 2 s: ") and lines[1].startswith("t = 5 s: e = ")
    # The numbers it prints are the tracking errors: small against the 0.5 rad amplitude.
    errors = [abs(float(re.search(r"e\|? (?:for t >= 2 s:|=) ([-+0-9.e]+)", line).group(1))) for line in lines]
    assert all(e < 2e-2 for e in errors)


def test_readme_main_job_command_is_the_cli():
    readme = (REPO / "README.md").read_text()
    # -v: pip shows cargo's progress through the build instead of minutes of silence.
    first = re.search(r"```sh\n(.*?)```", readme, flags=re.S).group(1)
    assert first == 'python3 -m venv .venv && .venv/bin/pip install -v ".[plot]" && .venv/bin/python -m dsmc paper --out figures\n'
    assert "about 5 minutes" in readme.split(first + "```", 1)[1].split("```", 1)[0]  # and says how long it takes


def test_readme_is_a_newcomers_page():
    """At most 10 KB (the measured figures live in docs/, beside their commands), standing alone."""
    readme = (REPO / "README.md").read_bytes()
    assert len(readme) <= 10 * 1024, len(readme)
    assert b"../shared" not in readme and b"shared/paper" not in readme


def test_readme_own_plant_example_tracks_through_its_load_step():
    """The designed motor tracks through its load step (9.2e-4 rad when written), and the report
    comes first; the N-channel example beside it tracks on both channels."""
    readme = (REPO / "README.md").read_text()
    section = readme.split("## Your own plant\n", 1)[1].split("\n## ", 1)[0]
    blocks = re.findall(r"```python\n(.*?)```", section, flags=re.S)
    assert len(blocks) == 2
    result = subprocess.run([sys.executable, "-c", blocks[0]], capture_output=True, text=True, check=True, timeout=120)
    report, last = result.stdout.rstrip("\n").rsplit("\n", 1)
    assert "output_limit" in report or "output limit" in report, report
    match = re.fullmatch(r"max \|e\| through the load step: ([-+0-9.e]+) rad", last)
    assert match, result.stdout
    assert 0.0 < float(match.group(1)) <= 2e-3
    channels = subprocess.run([sys.executable, "-c", "import numpy as np\nimport dsmc\n" + blocks[1]],
                              capture_output=True, text=True, check=True, timeout=120)
    errors = re.fullmatch(r"max \|e\| for t >= 2 s: \[(.*)\]\n", channels.stdout)
    assert errors, channels.stdout
    values = [float(v) for v in errors.group(1).split()]
    assert len(values) == 2 and all(0.0 < v < 2e-2 for v in values)


def test_readme_links_resolve():
    readme = (REPO / "README.md").read_text()
    links = re.findall(r"\]\(([^)#]+)\)", readme)
    assert links
    for link in links:
        assert (REPO / link).exists(), link


def test_readme_links_every_guide_in_docs():
    """A newcomer finds each guide from the README (the tuner's and MuJoCo's once were not)."""
    readme = (REPO / "README.md").read_text()
    linked = set(re.findall(r"\]\((docs/[^)#]+\.md)", readme))
    guides = {f"docs/{p.name}" for p in (REPO / "docs").glob("*.md")}
    assert guides <= linked, sorted(guides - linked)
