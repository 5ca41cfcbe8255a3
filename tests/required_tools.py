"""Tests that need an external program: skipped on a developer's machine, failed in CI.

``CI=true`` (set by CI services and by ``.ci/run``'s callers) means every tool the project
lists in ``.ci/apt-packages.txt`` must be there, so a missing one fails the tests that need
it instead of letting them skip with a warning nobody reads.
"""

from __future__ import annotations

import functools
import os

import pytest


def in_ci() -> bool:
    """Whether the tests run in CI (environment variable CI=true)."""
    return os.environ.get("CI", "").lower() == "true"


def needs_tool(found: bool, reason: str):
    """Decorator: the test runs if ``found``; else it skips, or fails under CI=true."""
    if found:
        return lambda test: test
    if not in_ci():
        return pytest.mark.skip(reason=reason)

    def decorate(test):
        @functools.wraps(test)
        def missing(*args, **kwargs):
            pytest.fail(f"{reason}; CI=true, so this test may not skip")

        return missing

    return decorate
