"""The simulation database: an embedded SQLite file (stdlib ``sqlite3``) with tables ``runs`` and
``samples``.

* ``runs``: one row per simulated grid point — vehicle name, category label (V1, V2, V3),
  the full parameter set as canonical JSON and its SHA-256, the integrator, the model version,
  the code version (``git describe``), the simulation wall time [s], an optional seed and the
  simulator's summary as JSON. Slope [deg], load [kg] and surface are also stored as columns
  for querying. ``UNIQUE(vehicle, params_sha256, model_version)`` makes reruns idempotent.
* ``samples``: the maximal-acceleration samples of a run (see :mod:`dynamics.sim.sampling`):
  speed [m/s], acceleration [m/s²], time [s], gear and the traction-limited flag.

Each run and its samples are written in ONE transaction (``BEGIN IMMEDIATE ... COMMIT``), so a
sweep killed with SIGKILL loses at most the runs still in flight, never a finished one, and a
rerun skips every finished run. The file is in WAL mode, so readers (export, fit) never block
the sweep's single writer.
"""

from __future__ import annotations

import hashlib
import json
import sqlite3
import subprocess
from collections.abc import Iterable, Iterator, Mapping
from contextlib import contextmanager
from dataclasses import dataclass, field
from datetime import UTC, datetime
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from dynamics.errors import ConfigError
from dynamics.files import check_output_path
from dynamics.sim.sampling import SampleSet

DB_SCHEMA_VERSION = 1

_SCHEMA = """
CREATE TABLE IF NOT EXISTS meta (
    key   TEXT PRIMARY KEY,
    value TEXT NOT NULL
);
CREATE TABLE IF NOT EXISTS runs (
    run_id        INTEGER PRIMARY KEY,
    vehicle       TEXT    NOT NULL,
    category      TEXT    NOT NULL,
    params_json   TEXT    NOT NULL,
    params_sha256 TEXT    NOT NULL,
    slope_deg     REAL    NOT NULL,
    load_kg       REAL    NOT NULL,
    surface       TEXT    NOT NULL,
    integrator    TEXT    NOT NULL,
    model_version TEXT    NOT NULL,
    code_version  TEXT    NOT NULL,
    wall_s        REAL    NOT NULL,
    seed          INTEGER,
    summary_json  TEXT    NOT NULL,
    n_samples     INTEGER NOT NULL,
    created_utc   TEXT    NOT NULL,
    UNIQUE (vehicle, params_sha256, model_version)
);
CREATE TABLE IF NOT EXISTS samples (
    run_id           INTEGER NOT NULL REFERENCES runs(run_id) ON DELETE CASCADE,
    k                INTEGER NOT NULL,
    v_mps            REAL    NOT NULL,
    a_mps2           REAL    NOT NULL,
    t_s              REAL    NOT NULL,
    gear             INTEGER NOT NULL,
    traction_limited INTEGER NOT NULL,
    PRIMARY KEY (run_id, k)
);
CREATE INDEX IF NOT EXISTS runs_by_category ON runs (category, surface, model_version);
"""


def canonical_json(data: Mapping[str, Any]) -> str:
    """Deterministic JSON (sorted keys, no spaces) used for hashing parameters."""
    return json.dumps(data, sort_keys=True, separators=(",", ":"), allow_nan=False)


def params_sha256(params: Mapping[str, Any]) -> str:
    """SHA-256 of the canonical JSON of a run's parameter set."""
    return hashlib.sha256(canonical_json(params).encode()).hexdigest()


def code_version(cwd: str | Path | None = None) -> str:
    """``git describe --always --dirty`` of the source tree, or ``"unknown"`` without git/commits."""
    where = Path(cwd) if cwd else Path(__file__).resolve().parent
    try:
        out = subprocess.run(
            ["git", "describe", "--always", "--dirty", "--tags"],
            cwd=where,
            capture_output=True,
            text=True,
            timeout=10,
            check=False,
        )
    except (OSError, subprocess.SubprocessError):
        return "unknown"
    return out.stdout.strip() if out.returncode == 0 and out.stdout.strip() else "unknown"


@dataclass(frozen=True)
class RunRecord:
    """Metadata of one finished run. ``params`` must contain ``slope_deg``, ``load_kg`` and
    ``surface``; ``wall_s`` is the simulation wall time in seconds."""

    vehicle: str
    category: str
    params: Mapping[str, Any]
    integrator: str
    model_version: str
    code_version: str
    wall_s: float
    summary: Mapping[str, Any] = field(default_factory=dict)
    seed: int | None = None

    @property
    def params_sha256(self) -> str:
        return params_sha256(self.params)


#: the first 16 bytes of every SQLite 3 file (https://sqlite.org/fileformat.html, "The Database Header")
SQLITE_MAGIC = b"SQLite format 3\x00"
#: the columns every table of ours must have
COLUMNS = {
    "meta": {"key", "value"},
    "runs": {"run_id", "vehicle", "category", "params_json", "params_sha256", "slope_deg", "load_kg", "surface",
             "integrator", "model_version", "code_version", "wall_s", "seed", "summary_json", "n_samples",
             "created_utc"},
    "samples": {"run_id", "k", "v_mps", "a_mps2", "t_s", "gear", "traction_limited"},
}
#: checks of the stored values, each a query counting the rows that fail it: a byte flipped in a
#: record can change a value's type or make it absurd without breaking SQLite's page structure
_VALUE_CHECKS = {
    "runs with a value of the wrong type": (
        "SELECT COUNT(*) FROM runs WHERE typeof(run_id) != 'integer' OR typeof(n_samples) != 'integer'"
        " OR typeof(vehicle) != 'text' OR typeof(category) != 'text' OR typeof(surface) != 'text'"
        " OR typeof(integrator) != 'text' OR typeof(model_version) != 'text' OR typeof(params_sha256) != 'text'"
        " OR typeof(code_version) != 'text' OR typeof(created_utc) != 'text'"
        " OR typeof(slope_deg) NOT IN ('real', 'integer') OR typeof(load_kg) NOT IN ('real', 'integer')"
        " OR typeof(wall_s) NOT IN ('real', 'integer') OR NOT json_valid(params_json) OR NOT json_valid(summary_json)"
    ),
    "runs with an impossible slope, load or wall time": (
        "SELECT COUNT(*) FROM runs WHERE abs(slope_deg) > 90 OR load_kg < 0 OR load_kg > 1e6"
        " OR wall_s < 0 OR wall_s > 1e7 OR n_samples < 0"
    ),
    "samples with a value of the wrong type": (
        "SELECT COUNT(*) FROM samples WHERE typeof(run_id) != 'integer' OR typeof(k) != 'integer'"
        " OR typeof(gear) != 'integer' OR typeof(traction_limited) != 'integer'"
        " OR typeof(v_mps) NOT IN ('real', 'integer') OR typeof(a_mps2) NOT IN ('real', 'integer')"
        " OR typeof(t_s) NOT IN ('real', 'integer')"
    ),
    "samples with an impossible speed, acceleration, time or gear": (
        "SELECT COUNT(*) FROM samples WHERE v_mps < 0 OR v_mps > 1000 OR abs(a_mps2) > 1000 OR t_s < 0"
        " OR t_s > 1e6 OR gear < 0 OR gear > 100 OR traction_limited NOT IN (0, 1)"
    ),
    "runs whose sample count does not match their samples": (
        "SELECT COUNT(*) FROM runs r WHERE r.n_samples != (SELECT COUNT(*) FROM samples s WHERE s.run_id = r.run_id)"
    ),
    "samples of no run": "SELECT COUNT(*) FROM samples WHERE run_id NOT IN (SELECT run_id FROM runs)",
}


def _damaged(path: Path, what: str) -> ConfigError:
    return ConfigError("db", f"{str(path)!r} is a damaged maxaccel database ({what}); nothing was changed")


def _check_tables(conn: sqlite3.Connection, path: Path) -> None:
    """Refuse a SQLite file without our meta table (not ours) and one of ours with a table or column
    missing, a page that SQLite cannot read, or stored values no run of ours writes (damaged)."""
    tables = {r[0] for r in conn.execute("SELECT name FROM sqlite_master WHERE type = 'table'")}
    if "meta" not in tables:
        raise ConfigError("db", f"{str(path)!r} is a SQLite file but not a maxaccel database (no meta table); "
                                "refusing to change it")
    row = conn.execute("SELECT value FROM meta WHERE key = 'schema_version'").fetchone()
    if row is None or str(row[0]) != str(DB_SCHEMA_VERSION):
        raise ConfigError("db", f"{str(path)!r} has schema version {row and row[0]!r}, expected {DB_SCHEMA_VERSION}")
    for table, columns in COLUMNS.items():
        if table not in tables:
            raise _damaged(path, f"table {table} is missing")
        have = {r[1] for r in conn.execute(f"PRAGMA table_info({table})")}
        if not columns <= have:
            raise _damaged(path, f"table {table} lacks column {sorted(columns - have)[0]}")
    problems = [str(r[0]) for r in conn.execute("PRAGMA quick_check(1)")]
    if problems != ["ok"]:
        raise _damaged(path, problems[0].replace("\n", " "))
    for what, sql in _VALUE_CHECKS.items():
        count = int(conn.execute(sql).fetchone()[0])
        if count:
            raise _damaged(path, f"{count} {what}")
    # every text of the runs must decode as UTF-8 (fetching raises sqlite3.OperationalError otherwise)
    for _ in conn.execute("SELECT vehicle, category, params_json, params_sha256, surface, integrator, model_version,"
                          " code_version, summary_json, created_utc FROM runs"):
        pass


def _open_existing(path: Path) -> sqlite3.Connection:
    """A connection to the existing file ``path`` after :func:`_check_tables` passed. Until then only
    reads are issued: a foreign or damaged file is refused exactly as it was found."""
    with path.open("rb") as fh:
        head = fh.read(len(SQLITE_MAGIC))
    if head != SQLITE_MAGIC:
        raise ConfigError("db", f"{str(path)!r} is not a SQLite database; refusing to change it")
    try:
        conn = sqlite3.connect(str(path), timeout=60.0, isolation_level=None)
    except sqlite3.Error as err:
        raise ConfigError("db", f"cannot open {str(path)!r}: {err}") from None
    try:
        _check_tables(conn, path)
    except (sqlite3.DatabaseError, UnicodeDecodeError) as err:  # a damaged schema text is not UTF-8
        conn.close()
        raise _damaged(path, str(err).splitlines()[0] if str(err) else type(err).__name__) from None
    except BaseException:
        conn.close()
        raise
    return conn


def _create(path: Path) -> sqlite3.Connection:
    """Create our tables in the new (absent or empty) file ``path``, in one transaction, so that a
    concurrent sweep sees either no tables or all of them."""
    try:
        conn = sqlite3.connect(str(path), timeout=60.0, isolation_level=None)
    except sqlite3.Error as err:
        raise ConfigError("db", f"cannot create {str(path)!r}: {err}") from None
    try:
        conn.execute("BEGIN IMMEDIATE")
        for statement in _SCHEMA.split(";"):
            if statement.strip():
                conn.execute(statement)
        conn.execute("INSERT OR IGNORE INTO meta(key, value) VALUES ('schema_version', ?)", (str(DB_SCHEMA_VERSION),))
        conn.execute("COMMIT")
    except sqlite3.DatabaseError as err:
        conn.close()
        raise ConfigError("db", f"cannot create {str(path)!r}: {err}") from None
    return conn


def connect(path: str | Path, *, create: bool = True) -> sqlite3.Connection:
    """Open a maxaccel database; with ``create`` (the sweep) make it if the file is absent or empty,
    switch it to WAL and enable foreign keys.

    Raises ConfigError, and changes nothing, if the path cannot be written (``create``), the file is
    missing (``create=False``), is not a SQLite file, is a SQLite file of someone else's (no ``meta``
    table), or is one of ours that is damaged (see :func:`_check_tables`)."""
    path = Path(path)
    if create:
        check_output_path(path, "db")
    elif not path.is_file():
        raise ConfigError("db", f"no database at {str(path)!r}")
    new = not path.exists() or path.stat().st_size == 0
    if new and not create:
        raise ConfigError("db", f"{str(path)!r} is an empty file, not a maxaccel database")
    if new:
        path.parent.mkdir(parents=True, exist_ok=True)
    conn = _create(path) if new else _open_existing(path)
    if create:
        try:
            conn.execute("PRAGMA journal_mode=WAL")
            conn.execute("PRAGMA synchronous=NORMAL")
            conn.execute("PRAGMA foreign_keys=ON")
        except sqlite3.DatabaseError as err:
            conn.close()
            raise ConfigError("db", f"cannot write {str(path)!r}: {err}") from None
    return conn


@contextmanager
def opened(path: str | Path, *, create: bool = False) -> Iterator[sqlite3.Connection]:
    """:func:`connect`, closed on exit; an SQLite error while the body reads or writes (a damaged
    page found late, text that is not UTF-8, a lock held too long) becomes one ConfigError."""
    conn = connect(path, create=create)
    try:
        yield conn
    except (sqlite3.Error, UnicodeDecodeError) as err:
        raise ConfigError("db", f"{str(path)!r}: {str(err).splitlines()[0] if str(err) else type(err).__name__}"
                                " (damaged or locked database)") from None
    finally:
        conn.close()


def finished_keys(conn: sqlite3.Connection, vehicle: str, model_version: str) -> set[str]:
    """Parameter hashes of the runs already in the database for this vehicle and model version."""
    rows = conn.execute(
        "SELECT params_sha256 FROM runs WHERE vehicle=? AND model_version=?", (vehicle, model_version)
    )
    return {r[0] for r in rows}


def write_run(conn: sqlite3.Connection, record: RunRecord, samples: SampleSet) -> int | None:
    """Write a run and its samples in one transaction. Returns the new ``run_id``, or None if the
    run (same vehicle, parameter hash and model version) is already present."""
    p = record.params
    try:
        slope_deg, load_kg, surface = float(p["slope_deg"]), float(p["load_kg"]), str(p["surface"])
    except KeyError as err:
        raise ConfigError("params", f"missing {err.args[0]!r}") from None
    summary = {k: _jsonable(v) for k, v in record.summary.items()}
    conn.execute("BEGIN IMMEDIATE")
    try:
        cur = conn.execute(
            "INSERT OR IGNORE INTO runs (vehicle, category, params_json, params_sha256, slope_deg, load_kg,"
            " surface, integrator, model_version, code_version, wall_s, seed, summary_json, n_samples,"
            " created_utc) VALUES (?,?,?,?,?,?,?,?,?,?,?,?,?,?,?)",
            (
                record.vehicle,
                record.category,
                canonical_json(p),
                record.params_sha256,
                slope_deg,
                load_kg,
                surface,
                record.integrator,
                record.model_version,
                record.code_version,
                float(record.wall_s),
                record.seed,
                json.dumps(summary, sort_keys=True),
                len(samples),
                datetime.now(UTC).isoformat(timespec="seconds"),
            ),
        )
        if cur.rowcount == 0:
            conn.execute("ROLLBACK")
            return None
        run_id = int(cur.lastrowid or 0)
        conn.executemany(
            "INSERT INTO samples (run_id, k, v_mps, a_mps2, t_s, gear, traction_limited)"
            " VALUES (?,?,?,?,?,?,?)",
            (
                (run_id, k, float(v), float(a), float(t), int(g), int(bool(tl)))
                for k, (v, a, t, g, tl) in enumerate(
                    zip(
                        samples.v_mps,
                        samples.a_mps2,
                        samples.t_s,
                        samples.gear,
                        samples.traction_limited,
                        strict=True,
                    )
                )
            ),
        )
        conn.execute("COMMIT")
    except BaseException:
        conn.execute("ROLLBACK")
        raise
    return run_id


def _jsonable(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


SAMPLE_COLUMNS = (
    "run_id",
    "vehicle",
    "category",
    "model_version",
    "integrator",
    "surface",
    "slope_deg",
    "load_kg",
    "k",
    "v_mps",
    "a_mps2",
    "t_s",
    "gear",
    "traction_limited",
)


def query_samples(
    conn: sqlite3.Connection,
    *,
    category: str | None = None,
    vehicle: str | None = None,
    surface: str | None = None,
    model_version: str | None = None,
    integrator: str | None = None,
) -> dict[str, NDArray[Any]]:
    """Samples joined with their run's parameters, as column arrays (:data:`SAMPLE_COLUMNS`).
    Each filter left as None matches everything. Ordered by run_id, then k."""
    where, args = [], []
    for col, val in (
        ("category", category),
        ("vehicle", vehicle),
        ("surface", surface),
        ("model_version", model_version),
        ("integrator", integrator),
    ):
        if val is not None:
            where.append(f"r.{col} = ?")
            args.append(val)
    sql = (
        "SELECT s.run_id, r.vehicle, r.category, r.model_version, r.integrator, r.surface, r.slope_deg,"
        " r.load_kg, s.k, s.v_mps, s.a_mps2, s.t_s, s.gear, s.traction_limited"
        " FROM samples s JOIN runs r USING (run_id)"
        + (" WHERE " + " AND ".join(where) if where else "")
        + " ORDER BY s.run_id, s.k"
    )
    rows = conn.execute(sql, args).fetchall()
    cols = list(zip(*rows, strict=True)) if rows else [() for _ in SAMPLE_COLUMNS]
    out: dict[str, NDArray[Any]] = {}
    for name, values in zip(SAMPLE_COLUMNS, cols, strict=True):
        if name in ("run_id", "k", "gear"):
            out[name] = np.asarray(values, dtype=np.int64)
        elif name == "traction_limited":
            out[name] = np.asarray(values, dtype=bool)
        elif name in ("slope_deg", "load_kg", "v_mps", "a_mps2", "t_s"):
            out[name] = np.asarray(values, dtype=np.float64)
        else:
            out[name] = np.asarray(values, dtype=object)
    return out


def query_runs(conn: sqlite3.Connection) -> list[dict[str, Any]]:
    """All runs as dicts (column name -> value), ordered by run_id."""
    cur = conn.execute("SELECT * FROM runs ORDER BY run_id")
    names = [d[0] for d in cur.description]
    return [dict(zip(names, row, strict=True)) for row in cur.fetchall()]


def content_sha256(conn: sqlite3.Connection, run_ids: Iterable[int] | None = None) -> str:
    """SHA-256 of the database *content* (runs' keys and their samples in a canonical order),
    independent of SQLite's page layout; restricted to ``run_ids`` if given."""
    ids = None if run_ids is None else sorted({int(i) for i in run_ids})
    runs = conn.execute(
        "SELECT run_id, vehicle, params_sha256, model_version FROM runs"
        " ORDER BY vehicle, params_sha256, model_version"
    ).fetchall()
    h = hashlib.sha256()
    wanted = None if ids is None else set(ids)
    for run_id, vehicle, p_hash, model_version in runs:
        if wanted is not None and run_id not in wanted:
            continue
        h.update(f"{vehicle}|{p_hash}|{model_version}\n".encode())
        for row in conn.execute(
            "SELECT k, v_mps, a_mps2, gear, traction_limited FROM samples WHERE run_id=? ORDER BY k",
            (run_id,),
        ):
            h.update(("{},{!r},{!r},{},{}\n".format(*row)).encode())
    return h.hexdigest()


def count_duplicates(conn: sqlite3.Connection) -> int:
    """Number of surplus rows sharing a (vehicle, params_sha256, model_version) key (0 if healthy)."""
    row = conn.execute(
        "SELECT COALESCE(SUM(c - 1), 0) FROM (SELECT COUNT(*) c FROM runs"
        " GROUP BY vehicle, params_sha256, model_version)"
    ).fetchone()
    return int(row[0])
