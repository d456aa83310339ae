"""The store a worker process writes to, opened once per process."""

from __future__ import annotations

from app.config import load_settings
from app.db import Database

_db: Database | None = None


def configure(database_url: str) -> None:
    """Open the store at ``database_url`` for the task functions of this process."""
    global _db
    if _db is not None:
        _db.dispose()
    _db = Database(database_url, load_settings().db_retry_s)


def database() -> Database:
    if _db is None:
        configure(load_settings().database_url)
    assert _db is not None
    return _db
