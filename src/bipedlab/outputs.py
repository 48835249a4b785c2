"""Writing a run's outputs: ``metrics.json`` and friends in an output folder."""

from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any, Mapping

import numpy as np


def _jsonable(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _jsonable(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v) for v in value]
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist())
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, (float, np.floating)):
        f = float(value)
        return f if math.isfinite(f) else None
    if hasattr(value, "value") and hasattr(value, "name"):  # Enum
        return _jsonable(value.value)
    return value


def to_jsonable(value: Any) -> Any:
    """Convert numpy scalars/arrays, enums and non-finite floats for JSON.

    Non-finite floats become ``None`` (JSON has no NaN).
    """
    return _jsonable(value)


def ensure_dir(path: str | Path) -> Path:
    """Create ``path`` (and parents) if needed and return it as a Path."""
    p = Path(path)
    p.mkdir(parents=True, exist_ok=True)
    return p


def write_json(path: str | Path, data: Any) -> Path:
    """Write ``data`` as pretty JSON (after :func:`to_jsonable`)."""
    p = Path(path)
    p.parent.mkdir(parents=True, exist_ok=True)
    p.write_text(json.dumps(to_jsonable(data), indent=2, sort_keys=True) + "\n")
    return p


def write_metrics(out_dir: str | Path, metrics: Mapping[str, Any]) -> Path:
    """Write ``out_dir/metrics.json`` (flat dict, SI units in key suffixes)."""
    return write_json(Path(out_dir) / "metrics.json", dict(metrics))

