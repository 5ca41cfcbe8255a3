"""Name -> separation method registry, so scenarios can pick a method by name."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any, TypeVar

from hexsep.separation.core import Separator

SeparatorType = TypeVar("SeparatorType", bound=type[Separator])

SEPARATION_METHODS: dict[str, type[Separator]] = {}
"""Registered methods, name -> Separator subclass; filled by ``register_method``."""


def register_method(name: str) -> Callable[[SeparatorType], SeparatorType]:
    """Class decorator registering a Separator subclass under ``name``.

    The class must accept a keyword-only ``seed: int`` (and any other keyword arguments
    passed to ``make_separator``). A name can be registered once.
    """
    if not isinstance(name, str) or not name:
        raise ValueError(f"method name must be a non-empty string, got {name!r}")

    def decorator(cls: SeparatorType) -> SeparatorType:
        if not (isinstance(cls, type) and issubclass(cls, Separator)):
            raise TypeError(f"{cls!r} is not a Separator subclass")
        if name in SEPARATION_METHODS and SEPARATION_METHODS[name] is not cls:
            raise ValueError(
                f"separation method {name!r} is already registered "
                f"({SEPARATION_METHODS[name].__qualname__})"
            )
        SEPARATION_METHODS[name] = cls
        return cls

    return decorator


def make_separator(name: str = "thesis", *, seed: int = 0, **kwargs: Any) -> Separator:
    """Return a new, unfitted separator of the method registered as ``name``.

    ``seed`` and ``kwargs`` go to the class's constructor. An unknown name raises ValueError
    listing the known ones.
    """
    try:
        cls = SEPARATION_METHODS[name]
    except KeyError:
        known = ", ".join(sorted(SEPARATION_METHODS)) or "none"
        raise ValueError(f"unknown separation method {name!r}; known methods: {known}") from None
    return cls(seed=seed, **kwargs)
