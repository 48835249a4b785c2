"""SQLite store of a sweep: the spec and one row per finished point.

Only the coordinating process writes (workers return their rows), every row is
committed as it arrives, so a killed sweep loses at most the points in flight.
"""

from __future__ import annotations

import json
import sqlite3
from pathlib import Path
from typing import Any

from bipedlab.exceptions import ConfigError
from bipedlab.sweep.grid import SweepSpec

COLUMNS = (
    ("mass_kg", "REAL"), ("speed_m_s", "REAL"), ("voltage_v", "REAL"), ("status", "TEXT"), ("feasible", "INTEGER"),
    ("drive_mass_kg", "REAL"), ("min_margin", "REAL"), ("iterations", "INTEGER"), ("converged", "INTEGER"),
    ("selected_json", "TEXT"), ("closest_json", "TEXT"), ("message", "TEXT"), ("elapsed_s", "REAL"),
)
NAMES = tuple(c for c, _ in COLUMNS)


class SweepStore:
    """The sweep's ``sweep.sqlite`` (``with SweepStore(path) as store: ...``)."""

    def __init__(self, path: str | Path) -> None:
        """Open (create) the store and lock it for this process.

        Raises:
            ConfigError: another process holds the store (a second sweep on the same ``--out``),
                or the file cannot be opened as a database.
        """
        self.path = Path(path)
        self.path.parent.mkdir(parents=True, exist_ok=True)
        self._lock = _lock(self.path.with_name(self.path.name + ".lock"))
        try:
            self._db = sqlite3.connect(self.path)
            self._db.execute("PRAGMA journal_mode=WAL")
            self._db.execute("CREATE TABLE IF NOT EXISTS meta (key TEXT PRIMARY KEY, value TEXT)")
            cols = ", ".join(f"{c} {t}" for c, t in COLUMNS)
            self._db.execute(f"CREATE TABLE IF NOT EXISTS points ({cols}, PRIMARY KEY (mass_kg, speed_m_s, voltage_v))")
            self._db.commit()
        except sqlite3.Error as exc:
            self._lock.close()
            raise ConfigError(f"{self.path}: cannot use it as the sweep store ({exc})", field="out") from None

    def __enter__(self) -> "SweepStore":
        return self

    def __exit__(self, *exc) -> None:
        self.close()

    def close(self) -> None:
        self._db.close()
        self._lock.close()  # releases the lock

    def bind(self, spec: SweepSpec) -> None:
        """Record ``spec``, or check it equals the one already stored (resume).

        Raises:
            ConfigError: the file holds a different sweep.
        """
        row = self._db.execute("SELECT value FROM meta WHERE key='spec'").fetchone()
        if row is None:
            self._db.execute("INSERT INTO meta VALUES ('spec', ?)", (spec.to_json(),))
            self._db.commit()
        elif SweepSpec.from_json(row[0]) != spec:
            raise ConfigError(f"{self.path} holds a different sweep; resume with the same options or use a new --out", field="out")

    def done(self) -> set[tuple[float, float, float]]:
        """Keys (mass, speed, voltage) of the finished points."""
        return {tuple(r) for r in self._db.execute("SELECT mass_kg, speed_m_s, voltage_v FROM points")}

    def put(self, row: dict[str, Any]) -> None:
        """Insert one finished point and commit."""
        values = [row.get(c) for c in NAMES]
        for i, c in enumerate(NAMES):
            if c.endswith("_json") and not isinstance(values[i], str):
                values[i] = json.dumps(values[i])
        self._db.execute(f"INSERT OR REPLACE INTO points VALUES ({', '.join('?' * len(NAMES))})", values)
        self._db.commit()

    def rows(self) -> list[dict[str, Any]]:
        """All finished points, sorted by (mass, speed, voltage)."""
        cur = self._db.execute(f"SELECT {', '.join(NAMES)} FROM points ORDER BY mass_kg, speed_m_s, voltage_v")
        out = []
        for r in cur:
            d = dict(zip(NAMES, r))
            for c in NAMES:
                if c.endswith("_json"):
                    d[c] = json.loads(d[c]) if d[c] else None
            d["feasible"], d["converged"] = bool(d["feasible"]), bool(d["converged"])
            out.append(d)
        return out


def _lock(path: Path):
    """An open file holding an exclusive lock on ``path`` (ConfigError if another process holds it)."""
    import fcntl
    import os

    fh = open(path, "a+")
    try:
        fcntl.flock(fh, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except OSError:
        fh.seek(0)
        holder = fh.read().strip() or "another process"
        fh.close()
        raise ConfigError(f"{path.parent / path.stem} is in use by {holder}: another sweep runs on this --out; wait for it or use another --out", field="out") from None
    fh.seek(0)
    fh.truncate()
    fh.write(f"pid {os.getpid()}")
    fh.flush()
    return fh
