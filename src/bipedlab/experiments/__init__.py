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


def _module_names() -> list[str]:
    return [info.name for info in pkgutil.iter_modules(__path__) if not info.name.startswith("_") and info.name != "base"]


def _experiments_of(module_name: str) -> list[Experiment]:
    module = importlib.import_module(f"{__name__}.{module_name}")
    return list(getattr(module, "EXPERIMENTS", ()) or ([module.EXPERIMENT] if hasattr(module, "EXPERIMENT") else []))


def _discover() -> dict[str, Experiment]:
    found: dict[str, Experiment] = {}
    for name in _module_names():
        for exp in _experiments_of(name):
            found[exp.name] = exp
    return found


def _from_its_module(name: str) -> Experiment | None:
    """``name`` looked up in the module its name starts with (``ch5-walk-absorption`` -> ``ch5_walk``), importing only that one."""
    parts = name.split("-")
    modules = set(_module_names())
    for i in range(len(parts), 0, -1):
        module = "_".join(parts[:i])
        if module in modules:
            return next((e for e in _experiments_of(module) if e.name == name), None)
    return None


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
    if _REGISTRY is None:  # one module imported, not all of them (start-up of every command that runs one)
        exp = _from_its_module(name)
        if exp is not None:
            return exp
    try:
        return _registry()[name]
    except KeyError:
        raise ConfigError(
            f"unknown experiment {name!r}; known: {', '.join(names()) or '(none)'}",
            field="name",
        ) from None
