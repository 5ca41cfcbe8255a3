"""Shared fixtures: scenarios and one full closed-loop run reused by several tests."""

from __future__ import annotations

import pytest

from hexsep.scenario import LoadScenario
from hexsep.simulate import Simulate


@pytest.fixture(scope="session")
def wind_45_run():
    """The default scenario over the whole thesis trajectory (about a minute of wall time)."""
    return Simulate(LoadScenario("wind_45"), plots=False)


@pytest.fixture(scope="session")
def no_disturbance_push_run():
    """No wind, up to the middle of sinus1: hover, approach and a steady push."""
    return Simulate(LoadScenario("no_disturbance", overrides=["{duration: 30.0}"]), plots=False)
