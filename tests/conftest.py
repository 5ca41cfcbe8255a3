"""Shared fixtures: scenarios and one full closed-loop run reused by several tests."""

from __future__ import annotations

import pytest
from hypothesis import settings
from threadpoolctl import threadpool_limits

from hexsep.scenario import LoadScenario
from hexsep.simulate import Simulate

# The suite gives the same answer on every machine it can: one BLAS / OpenMP thread (a
# threaded reduction may sum in another order on another core count), and Hypothesis's
# examples drawn from a fixed seed rather than the clock. What still differs between CPUs
# (OpenBLAS picks its kernels by the processor) is kept out of the tests' bounds: a bound is
# derived from the maths with a margin, never tuned to one machine's last digits.
threadpool_limits(1)
settings.register_profile("deterministic", derandomize=True, print_blob=True)
settings.load_profile("deterministic")


@pytest.fixture(scope="session")
def wind_45_run():
    """The default scenario over the whole thesis trajectory (about a minute of wall time)."""
    return Simulate(LoadScenario("wind_45"), plots=False)


@pytest.fixture(scope="session")
def no_disturbance_push_run():
    """No wind, up to the middle of sinus1: hover, approach and a steady push."""
    return Simulate(LoadScenario("no_disturbance", overrides=["{duration: 30.0}"]), plots=False)
