"""RFC 9457 problem details: one exception type and the handlers that render every error as problem+json."""

from __future__ import annotations

import logging
from typing import Any, Iterable

from fastapi import FastAPI, Request
from fastapi.exceptions import RequestValidationError
from fastapi.responses import JSONResponse
from pydantic import ValidationError
from sqlalchemy.exc import DBAPIError
from starlette.exceptions import HTTPException as StarletteHTTPException

from .db import is_transient

PROBLEM_JSON = "application/problem+json"
TYPE_BASE = "https://tsb.invalid/problems/"
log = logging.getLogger("tsb.api")

_TITLES = {400: "Bad request", 401: "Unauthorized", 403: "Forbidden", 404: "Not found", 405: "Method not allowed",
           406: "Not acceptable", 409: "Conflict", 413: "Content too large", 415: "Unsupported media type",
           422: "Unprocessable content", 429: "Too many requests", 500: "Internal server error",
           503: "Service unavailable"}


class Problem(Exception):
    """An error the API reports as problem+json with ``status``, a short ``title`` and a ``detail``."""

    def __init__(self, status: int, detail: str, *, type_: str | None = None, title: str | None = None,
                 headers: dict[str, str] | None = None, **extra: Any):
        super().__init__(detail)
        self.status = status
        self.detail = detail
        self.type = TYPE_BASE + (type_ or str(status))
        self.title = title or _TITLES.get(status, "Error")
        self.headers = headers or {}
        self.extra = extra


def not_found(what: str) -> Problem:
    return Problem(404, f"{what} not found", type_="not-found")


def field_errors(errors: Iterable[dict[str, Any]], strip: int = 0) -> list[dict[str, Any]]:
    """Pydantic errors as ``{field, pointer, rule, message}``: the field path, a JSON pointer and the rule broken."""
    out = []
    for e in errors:
        loc = [str(p) for p in e.get("loc", ())][strip:]
        path = ""
        for p in loc:
            path += f"[{p}]" if p.isdigit() else (f".{p}" if path else p)
        out.append({"field": path or "(body)", "pointer": "/" + "/".join(loc), "rule": e.get("type", "invalid"),
                    "message": e.get("msg", "")})
    return out


def validation_problem(errors: list[dict[str, Any]], detail: str = "the request is not valid") -> Problem:
    return Problem(422, detail, type_="validation", title="Validation failed", errors=errors)


def problem_response(p: Problem, instance: str | None = None) -> JSONResponse:
    body: dict[str, Any] = {"type": p.type, "title": p.title, "status": p.status, "detail": p.detail}
    if instance:
        body["instance"] = instance
    body.update(p.extra)
    return JSONResponse(body, status_code=p.status, media_type=PROBLEM_JSON, headers=p.headers)


def install(app: FastAPI) -> None:
    """Register handlers so that no error leaves the API as anything but problem+json."""

    @app.exception_handler(Problem)
    async def _problem(request: Request, exc: Problem) -> JSONResponse:
        return problem_response(exc, request.url.path)

    @app.exception_handler(RequestValidationError)
    async def _request_validation(request: Request, exc: RequestValidationError) -> JSONResponse:
        errs = exc.errors()
        if any(e.get("type") == "json_invalid" for e in errs):
            detail = "the body is not valid JSON"
        else:
            detail = "the request is not valid"
        return problem_response(validation_problem(field_errors(errs, strip=1), detail), request.url.path)

    @app.exception_handler(ValidationError)
    async def _validation(request: Request, exc: ValidationError) -> JSONResponse:
        return problem_response(validation_problem(field_errors(exc.errors())), request.url.path)

    @app.exception_handler(StarletteHTTPException)
    async def _http(request: Request, exc: StarletteHTTPException) -> JSONResponse:
        p = Problem(exc.status_code, str(exc.detail), headers=dict(exc.headers or {}))
        return problem_response(p, request.url.path)

    @app.exception_handler(OverflowError)
    async def _overflow(request: Request, exc: OverflowError) -> JSONResponse:
        return problem_response(validation_problem(
            [{"field": "(body)", "pointer": "/", "rule": "out_of_range", "message": str(exc)}],
            "a number in the request is out of range"), request.url.path)

    @app.exception_handler(DBAPIError)
    async def _database(request: Request, exc: DBAPIError) -> JSONResponse:
        if is_transient(exc):  # rolled back as a whole; the client may retry
            log.warning("database unavailable on %s %s: %s", request.method, request.url.path, type(exc).__name__)
            return problem_response(Problem(503, "the database is briefly unavailable; retry shortly",
                                            type_="unavailable", headers={"Retry-After": "5"}), request.url.path)
        log.exception("database error on %s %s", request.method, request.url.path)
        return problem_response(Problem(500, "an unexpected error occurred; it has been logged"), request.url.path)

    @app.exception_handler(Exception)
    async def _unexpected(request: Request, exc: Exception) -> JSONResponse:
        log.exception("unhandled error on %s %s", request.method, request.url.path)
        return problem_response(Problem(500, "an unexpected error occurred; it has been logged"), request.url.path)
