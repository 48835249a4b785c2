"""SQLite store of a gait library: the spec, and one row per finished grid point.

Only the coordinating process writes; every row is committed as it arrives, so a killed
build loses at most the points in flight and the same command resumes it. Failed points
are rows too (``converged = 0`` with the solver's status).
"""

from __future__ import annotations

import io
import sqlite3
from pathlib import Path
from typing import Any

import numpy as np

from bipedlab.exceptions import ConfigError
from bipedlab.library.spec import LibrarySpec
from bipedlab.sweep.store import _lock

STORE_FILE = "library.sqlite"
COLUMNS = (
    ("speed_m_s", "REAL"), ("step_time_s", "REAL"), ("slope_deg", "REAL"), ("turn_rate_rad_s", "REAL"),
    ("status", "TEXT"), ("converged", "INTEGER"), ("iterations", "INTEGER"), ("solve_time_s", "REAL"), ("cost", "REAL"),
    ("warm_started", "INTEGER"), ("dynamics_residual", "REAL"), ("max_violation", "REAL"), ("message", "TEXT"), ("solution", "BLOB"),
)
NAMES = tuple(c for c, _ in COLUMNS)
KEY = NAMES[:4]


def pack_arrays(arrays: dict[str, np.ndarray]) -> bytes:
    """Arrays as ``.npz`` bytes (no pickles)."""
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def unpack_arrays(blob: bytes) -> dict[str, np.ndarray]:
    with np.load(io.BytesIO(blob), allow_pickle=False) as z:
        return {k: z[k] for k in z.files}


class LibraryStore:
    """``DIR/library.sqlite``, opened for building (``with LibraryStore(path) as s: ...``)."""

    def __init__(self, path: str | Path, *, readonly: bool = False) -> None:
        """Open (create, unless ``readonly``) the store; a writer locks it for this process.

        Raises:
            ConfigError: another build holds it, it is missing (``readonly``), or not a library.
        """
        self.path = Path(path)
        self._lock = None
        if readonly:
            if not self.path.is_file():
                raise ConfigError(f"{self.path.parent}: no gait library there (no {STORE_FILE}); build one with `bipedlab library build`", field="library")
            self._db = _connect(f"file:{self.path}?mode=ro", uri=True, path=self.path)
        else:
            self.path.parent.mkdir(parents=True, exist_ok=True)
            self._lock = _lock(self.path.with_name(self.path.name + ".lock"))
            self._db = _connect(str(self.path), path=self.path)
            try:
                self._db.execute("PRAGMA journal_mode=WAL")
                self._db.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)")
                cols = ", ".join(f"{c} {t}" for c, t in COLUMNS)
                self._db.execute(f"CREATE TABLE IF NOT EXISTS gaits ({cols}, PRIMARY KEY ({', '.join(KEY)}))")
                self._db.commit()
            except sqlite3.Error as exc:
                self.close()
                raise ConfigError(f"{self.path}: not a gait library ({exc})", field="library") from None

    def __enter__(self) -> "LibraryStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._db.close()
        if self._lock is not None:
            self._lock.close()

    def bind(self, spec: LibrarySpec) -> None:
        """Record ``spec`` or check that it equals the stored one (resume).

        Raises:
            ConfigError: the store holds another library.
        """
        row = self._db.execute("SELECT value FROM meta WHERE key='spec'").fetchone()
        if row is None:
            self._db.execute("INSERT INTO meta VALUES ('spec', ?)", (spec.to_json(),))
            self._db.commit()
        elif LibrarySpec.from_json(row[0]) != spec:
            raise ConfigError(f"{self.path} holds a different library; resume with the same options or use a new --out", field="out")

    def spec(self) -> LibrarySpec:
        """The stored spec.

        Raises:
            ConfigError: no spec (an empty or foreign file) or an unreadable one.
        """
        try:
            row = self._db.execute("SELECT value FROM meta WHERE key='spec'").fetchone()
            if row is None:
                raise ConfigError(f"{self.path}: an empty gait library (no spec stored)", field="library")
            return LibrarySpec.from_json(row[0])
        except (sqlite3.Error, ValueError, TypeError, KeyError) as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(f"{self.path}: not a readable gait library ({str(exc).splitlines()[0] if str(exc) else type(exc).__name__})", field="library") from None

    def put_meta(self, name: str, value: str) -> None:
        """Store a named text (e.g. the model's coordinates) and commit."""
        self._db.execute("INSERT OR REPLACE INTO meta VALUES (?, ?)", (name, value))
        self._db.commit()

    def meta(self, name: str) -> str | None:
        """A stored named text, or None."""
        try:
            row = self._db.execute("SELECT value FROM meta WHERE key=?", (name,)).fetchone()
        except sqlite3.Error as exc:
            raise ConfigError(f"{self.path}: not a readable gait library ({exc})", field="library") from None
        return row[0] if row else None

    def done(self) -> set[tuple[float, ...]]:
        """Keys of the finished points (converged or failed)."""
        return {tuple(r) for r in self._db.execute(f"SELECT {', '.join(KEY)} FROM gaits")}

    def put(self, row: dict[str, Any]) -> None:
        """Insert one finished point and commit."""
        self._db.execute(f"INSERT OR REPLACE INTO gaits VALUES ({', '.join('?' * len(NAMES))})", [row.get(c) for c in NAMES])
        self._db.commit()

    def rows(self, *, solutions: bool = False) -> list[dict[str, Any]]:
        """All finished points (``solution`` blobs only when asked), sorted by key.

        Raises:
            ConfigError: the table is missing or unreadable (a corrupt file).
        """
        cols = NAMES if solutions else NAMES[:-1]
        try:
            cur = self._db.execute(f"SELECT {', '.join(cols)} FROM gaits ORDER BY {', '.join(KEY)}")
            return [dict(zip(cols, r)) for r in cur]
        except sqlite3.Error as exc:
            raise ConfigError(f"{self.path}: not a readable gait library ({exc})", field="library") from None

    def solution(self, key: tuple[float, ...]) -> dict[str, np.ndarray] | None:
        """The stored solution arrays of a converged point, or None."""
        row = self._db.execute(f"SELECT solution FROM gaits WHERE converged=1 AND {' AND '.join(f'{k}=?' for k in KEY)}", key).fetchone()
        return unpack_arrays(row[0]) if row and row[0] else None


def _connect(target: str, *, path: Path, uri: bool = False) -> sqlite3.Connection:
    try:
        db = sqlite3.connect(target, uri=uri)
        db.execute("SELECT name FROM sqlite_master LIMIT 1").fetchall()  # a non-database file fails here
        return db
    except sqlite3.Error as exc:
        raise ConfigError(f"{path}: not a gait library ({exc})", field="library") from None
