"""Results pages on the embedded default: the API with the real local pool (tests/app's service), signed-in clients."""

from __future__ import annotations

import re
from typing import Iterator

import httpx
import pytest
from fastapi.testclient import TestClient

from tests.app.conftest import Service, start_service

CSRF = re.compile(r'name="csrf" value="([^"]+)"')


def csrf_of(html: str) -> str:
    m = CSRF.search(html)
    assert m, "no CSRF field on the page"
    return m.group(1)


def sign_in(client: TestClient | httpx.Client, key: str) -> httpx.Response:
    form = client.get("/ui/login")
    assert form.status_code == 200, form.text
    return client.post("/ui/login", data={"api_key": key, "csrf": csrf_of(form.text), "next": "/ui/jobs"},
                       follow_redirects=False)


@pytest.fixture(scope="module")
def service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Service]:
    yield from start_service(f"sqlite:///{tmp_path_factory.mktemp('pages') / 'tsb.db'}")


def browser_client(service: Service) -> TestClient:
    """Another cookie jar on the running app (its lifespan is owned by the service's client)."""
    return TestClient(service.app, base_url="http://testserver")
