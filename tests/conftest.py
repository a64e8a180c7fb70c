"""Shared setup of the Python tests: the paper's closed loop, run once per session."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
from hypothesis import settings

import dsmc

# The property and fuzz tests draw the same examples on every run unless told otherwise, so that
# a failure in CI is the code's, reproducible, and never the luck of the draw; a long run that
# explores new examples: HYPOTHESIS_PROFILE=explore DSMC_FUZZ_EXAMPLES=... python -m pytest ...
settings.register_profile("repeatable", derandomize=True)
settings.register_profile("explore", derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "repeatable"))

#: The repository root (tests/..).
REPO = Path(__file__).resolve().parent.parent

#: x(0) of Section 4.
X0 = (0.5, -1.0)


@pytest.fixture(scope="session")
def paper_sim() -> dsmc.Simulation:
    """Section 4 with the paper's controller exactly (T = 1 s), 10 s at 1 kHz, continuous mode,
    measured acceleration."""
    controller = dsmc.Controller.paper(terminal_time=1.0)
    return dsmc.simulate(controller, dsmc.InvertedPendulum(), dsmc.Sine.paper(), X0, horizon=10.0, dt=1e-3)
