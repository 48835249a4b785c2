"""The exception hierarchy of bipedlab.

Every error a user can cause is a :class:`BipedlabError`. Input errors also
subclass :class:`ValueError`. Each class carries the CLI exit code it maps to
(2: bad input, 3: infeasible / did not converge).
"""

from __future__ import annotations

import math
from typing import Any


class BipedlabError(Exception):
    """Base class of all bipedlab errors."""

    exit_code: int = 1


class ModelError(BipedlabError, ValueError):
    """A robot description is malformed (bad mass, inertia, axis, file...).

    Attributes:
        element: name of the offending link/joint/field, when known.
        problems: the single errors when this one reports several (every problem of a file at once).
    """

    exit_code = 2

    def __init__(self, message: str, *, element: str | None = None, problems: tuple["ModelError", ...] = ()) -> None:
        super().__init__(message)
        self.element = element
        self.problems = tuple(problems)


class ConfigError(BipedlabError, ValueError):
    """A parameter or option is out of range or unknown.

    Attributes:
        field: name of the offending parameter, when known.
    """

    exit_code = 2

    def __init__(self, message: str, *, field: str | None = None) -> None:
        super().__init__(message)
        self.field = field


class InfeasibleProblem(BipedlabError):
    """An optimization or selection problem has no (found) solution.

    Attributes:
        status: solver status string (e.g. IPOPT's ``return_status``).
        violations: largest constraint violations by group name.
        diagnostics: free-form extra information (JSON-able).
    """

    exit_code = 3

    def __init__(
        self,
        message: str,
        *,
        status: str | None = None,
        violations: dict[str, float] | None = None,
        diagnostics: dict[str, Any] | None = None,
    ) -> None:
        super().__init__(message)
        self.status = status
        self.violations = dict(violations or {})
        self.diagnostics = dict(diagnostics or {})


class NumericalError(BipedlabError):
    """A result is not a number (NaN, inf) or the simulation went unstable: exit 3, never a silent exit 0.

    Attributes:
        keys: the affected metrics or quantities, when known.
    """

    exit_code = 3

    def __init__(self, message: str, *, keys: list[str] | None = None) -> None:
        super().__init__(message)
        self.keys = list(keys or [])


class Interrupted(KeyboardInterrupt):
    """SIGINT, SIGTERM or SIGHUP arrived (a KeyboardInterrupt, so every Ctrl-C handler also sees it).

    Attributes:
        signum: the signal's number; the CLI exits with 128 + it.
    """

    def __init__(self, signum: int) -> None:
        super().__init__(signum)
        self.signum = int(signum)


def require(condition: bool, message: str, *, field: str | None = None) -> None:
    """Raise :class:`ConfigError` with ``message`` unless ``condition`` holds."""
    if not condition:
        raise ConfigError(message, field=field)


def is_finite_number(value: Any) -> bool:
    """True for a finite real number; False for NaN, +-inf and anything ``math.isfinite`` rejects (a string, None).

    The check behind the ``ConfigError`` of a parameter that must be a finite number.
    """
    try:
        return math.isfinite(value)
    except TypeError:
        return False


NAMES_SHOWN = 12
"""Most names an error message lists (e.g. a model's links); the rest are counted."""


def name_list(names: Any, limit: int = NAMES_SHOWN) -> str:
    """``"a, b, c"``, or the first ``limit`` names and ``"... and N more"``: a message stays readable for a 1000-link model."""
    items = [str(n) for n in names]
    if not items:
        return "(none)"
    if len(items) <= limit:
        return ", ".join(items)
    return f"{', '.join(items[:limit])}, ... and {len(items) - limit} more"
