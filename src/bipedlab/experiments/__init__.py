"""Thesis experiments: one module per experiment, discovered by name.

Each experiment module defines a module-level ``EXPERIMENT`` of type
:class:`bipedlab.experiments.base.Experiment` (name, config dataclass, ``run``).
``bipedlab experiment run NAME --out DIR`` and the tests call the same ``run``.
"""

from __future__ import annotations

import importlib
import pkgutil

from bipedlab.exceptions import ConfigError
from bipedlab.experiments.base import Experiment, ExperimentResult

__all__ = ["Experiment", "ExperimentResult", "get", "names"]


def _discover() -> dict[str, Experiment]:
    found: dict[str, Experiment] = {}
    for info in pkgutil.iter_modules(__path__):
        if info.name.startswith("_") or info.name == "base":
            continue
        module = importlib.import_module(f"{__name__}.{info.name}")
        for exp in getattr(module, "EXPERIMENTS", ()) or (
            [module.EXPERIMENT] if hasattr(module, "EXPERIMENT") else []
        ):
            found[exp.name] = exp
    return found


_REGISTRY: dict[str, Experiment] | None = None


def _registry() -> dict[str, Experiment]:
    global _REGISTRY
    if _REGISTRY is None:
        _REGISTRY = _discover()
    return _REGISTRY


def names() -> list[str]:
    """Names of all registered experiments, sorted."""
    return sorted(_registry())


def get(name: str) -> Experiment:
    """The experiment called ``name``.

    Raises:
        ConfigError: unknown name (the message lists the known ones).
    """
    try:
        return _registry()[name]
    except KeyError:
        raise ConfigError(
            f"unknown experiment {name!r}; known: {', '.join(names()) or '(none)'}",
            field="name",
        ) from None
