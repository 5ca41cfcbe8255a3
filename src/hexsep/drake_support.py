"""What the installed Drake offers the plant, checked before anything is built.

hexsep runs on Drake 1.51 to 1.58. Drake removed the TAMSI contact solver after 1.51
(it was deprecated for removal "on or after 2026-09-01"), so ``tamsi`` is selectable only
where the installed Drake still has it; the default, ``lagged`` (SAP-based), exists in all.
"""

from __future__ import annotations

import math
from importlib.metadata import PackageNotFoundError, version

from pydrake.multibody.plant import DiscreteContactApproximation, MultibodyPlantConfig

from hexsep.params import ConfigError


def contact_approximations() -> list[str]:
    """The ``discrete_contact_approximation`` names the installed Drake accepts, sorted.

    Read from Drake's ``DiscreteContactApproximation`` enum (``kTamsi`` -> ``tamsi``).
    """
    return sorted(name[1:].lower() for name in DiscreteContactApproximation.__members__)


def drake_version() -> str:
    """The installed Drake's version string (package metadata), or "" if unknown."""
    try:
        return version("drake")
    except PackageNotFoundError:
        return ""


def has_tamsi() -> bool:
    """True when the installed Drake still has the TAMSI contact solver."""
    return "tamsi" in contact_approximations()


def validate_plant_config(config: MultibodyPlantConfig, available: list[str] | None = None):
    """Raises ConfigError naming ``plant.<field>`` if the installed Drake cannot build it.

    ``available`` defaults to :func:`contact_approximations`. A discrete plant (time_step > 0)
    needs a discrete contact approximation this Drake has.
    """
    if not (math.isfinite(config.time_step) and config.time_step > 0):
        raise ConfigError(f"plant.time_step must be > 0 [s], got {config.time_step}")
    available = contact_approximations() if available is None else available
    name = config.discrete_contact_approximation
    if name not in available:
        drake = drake_version() or "the installed version"
        raise ConfigError(
            f"plant.discrete_contact_approximation {name!r} is not available in Drake {drake}; "
            f"allowed here: {', '.join(repr(a) for a in available)}")
