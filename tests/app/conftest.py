"""The API on a real store (SQLite and PostgreSQL) with the real local worker pool."""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any, Iterator

import pytest
from fastapi.testclient import TestClient

from app.accounts import create_team
from app.config import Settings
from app.main import create_app

SMALL_SWEEP = {"kind": "deterministic", "speeds_kmh": [250.0, 300.0]}
FINAL = ("succeeded", "failed", "cancelled")


@dataclass
class Service:
    client: TestClient
    app: Any
    admin_key: str

    def headers(self, key: str | None = None) -> dict[str, str]:
        return {"Authorization": f"Bearer {key or self.admin_key}"}

    def new_team(self, name: str) -> str:
        r = self.client.post("/v1/teams", json={"name": name}, headers=self.headers())
        assert r.status_code == 201, r.text
        return r.json()["key"]["token"]

    def submit(self, key: str, body: dict[str, Any], **headers: str) -> Any:
        return self.client.post("/v1/jobs", json=body, headers={**self.headers(key), **headers})

    def wait(self, key: str, job_id: str, timeout_s: float = 120.0) -> dict[str, Any]:
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            job = self.client.get(f"/v1/jobs/{job_id}", headers=self.headers(key)).json()
            if job["state"] in FINAL:
                return job
            time.sleep(0.2)
        raise AssertionError(f"job {job_id} did not finish in {timeout_s} s: {job}")


def start_service(database_url: str) -> Iterator[Service]:
    settings = Settings(database_url=database_url, dispatcher="local", local_workers=1, max_body_bytes=200_000)
    app = create_app(settings)
    with TestClient(app) as client:
        with app.state.db.transaction() as s:
            key = create_team(s, "admin", is_admin=True).key.token
        yield Service(client, app, key)


@pytest.fixture(scope="module", params=["sqlite", "postgresql"])
def service(request: pytest.FixtureRequest, tmp_path_factory: pytest.TempPathFactory) -> Iterator[Service]:
    """The API on each store; PostgreSQL gets a fresh database, SQLite a fresh file."""
    if request.param == "sqlite":
        url = f"sqlite:///{tmp_path_factory.mktemp('sqlite') / 'tsb.db'}"
    else:
        url = request.getfixturevalue("pg_url")
        from sqlalchemy import create_engine, text

        engine = create_engine(url)
        with engine.begin() as conn:  # one module's tables at a time in the session database
            conn.execute(text("DROP SCHEMA public CASCADE; CREATE SCHEMA public"))
        engine.dispose()
    yield from start_service(url)
