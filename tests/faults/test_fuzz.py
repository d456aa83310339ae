"""Schemathesis fuzzing of the OpenAPI document (bounded examples per operation): no 5xx, responses match the schema."""

from __future__ import annotations

import os
from pathlib import Path

import pytest
import schemathesis
from fastapi.testclient import TestClient
from hypothesis import HealthCheck, settings
from schemathesis.checks import not_a_server_error, response_schema_conformance

from app.accounts import create_team
from app.config import Settings
from app.main import create_app

_DB = Path(os.environ.get("TMPDIR", "/tmp")) / f"tsb-fuzz-{os.getpid()}.db"
APP = create_app(Settings(database_url=f"sqlite:///{_DB}", dispatcher="local", local_workers=1, submit_burst=10_000,
                          submit_rate_per_min=1e6, max_active_jobs_per_team=10_000, reaper_interval_s=0))
schema = schemathesis.openapi.from_asgi("/openapi.json", APP)
EXAMPLES = int(os.environ.get("TSB_FUZZ_EXAMPLES", "10"))


@pytest.fixture(scope="module")
def key() -> str:
    with TestClient(APP):
        pass  # runs the migrations
    with TestClient(APP) as client:
        with APP.state.db.transaction() as s:
            token = create_team(s, "fuzz-admin", is_admin=True).key.token
        yield token
    _DB.unlink(missing_ok=True)


@schema.parametrize()
@settings(max_examples=EXAMPLES, deadline=None, suppress_health_check=list(HealthCheck))
def test_api_fuzz(case: schemathesis.Case, key: str) -> None:
    with TestClient(APP):
        case.call_and_validate(headers={"Authorization": f"Bearer {key}"},
                               checks=[not_a_server_error, response_schema_conformance])
