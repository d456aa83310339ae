"""Job data in the store: inputs, chunks, samples with their arrays, results with checksums.

Every function works inside the caller's transaction; nothing here commits.
"""

from __future__ import annotations

import json
from typing import Any, Sequence

import numpy as np
from pydantic import TypeAdapter
from sqlalchemy import select
from sqlalchemy.orm import Session

from solver import Case
from solver import studies

from .arrays import canonical_json, pack, sha256, unpack
from .models import CaseRow, Chunk, Job, ResultRow, SampleArray, SampleRow, utcnow

ANALYSIS = TypeAdapter(studies.Analysis)


class IntegrityError(RuntimeError):
    """A stored document no longer matches its checksum."""


def lock_job(s: Session, job_id: str) -> Job | None:
    """The job row, locked for update (PostgreSQL row lock; SQLite holds the write lock already)."""
    return s.scalars(select(Job).where(Job.id == job_id).with_for_update()).first()


def job_inputs(s: Session, job: Job) -> tuple[Case, Any]:
    case_row = s.get(CaseRow, job.case_id)
    assert case_row is not None
    return Case.model_validate_json(case_row.canonical_json), ANALYSIS.validate_json(job.analysis_json)


def finish_job(job: Job, state: str, error: str | None = None) -> None:
    job.state, job.error, job.finished_at = state, error, utcnow()


def add_chunks(s: Session, job: Job, chunks: Sequence[Any]) -> None:
    """One row per planned chunk; sets the job's chunk and sample totals."""
    total = 0
    for c in chunks:
        n = max(1, len(c.points))
        s.add(Chunk(job_id=job.id, index=c.index, spec=c.to_dict(), n_samples=n))
        total += n
    job.chunks_total, job.samples_total = len(chunks), total


def add_samples(s: Session, job: Job, samples: Sequence[Any]) -> None:
    """Sample rows with maxima and compressed histories (unique per job, chunk, point and speed)."""
    for x in samples:
        row = SampleRow(job_id=job.id, chunk=x.chunk, point=x.point, speed_kmh=float(x.speed_kmh), kind=x.kind,
                        status=x.status, error=x.error, maxima=_finite(x.maxima), extras=_finite(x.extras or {}))
        s.add(row)
        s.flush()
        for name, value in (x.histories or {}).items():
            p = pack(np.asarray(value))
            s.add(SampleArray(sample_id=row.id, name=name, dtype=p.dtype, shape=p.shape, codec=p.codec, data=p.data))


def _finite(value: Any) -> Any:
    """JSON-safe copy: NumPy values become Python ones, NaN/inf become None (JSON has no such numbers)."""
    if isinstance(value, dict):
        return {str(k): _finite(v) for k, v in value.items()}
    if isinstance(value, (list, tuple, np.ndarray)):
        return [_finite(v) for v in value]
    if isinstance(value, np.generic):
        value = value.item()
    if isinstance(value, float) and not np.isfinite(value):
        return None
    return value


def sample_histories(s: Session, sample_id: str, names: Sequence[str] | None = None) -> dict[str, np.ndarray]:
    q = select(SampleArray).where(SampleArray.sample_id == sample_id)
    if names is not None:
        q = q.where(SampleArray.name.in_(list(names)))
    return {a.name: unpack(a.dtype, a.shape, a.codec, a.data) for a in s.scalars(q)}


def history_speeds(analysis: Any) -> list[float]:
    """Speeds whose histories the reduce reads: the PDF speeds of a stochastic study, none otherwise."""
    return [float(v) for v in getattr(analysis, "pdf_speeds_kmh", [])]


def load_samples(s: Session, job_id: str, speeds: Sequence[float] = ()) -> list[Any]:
    """Every stored sample of the job as solver ``Sample`` objects, in (chunk, point) order.

    Histories are loaded only for samples at ``speeds`` (the rest stay in the store).
    """
    rows = s.scalars(select(SampleRow).where(SampleRow.job_id == job_id)
                     .order_by(SampleRow.chunk, SampleRow.point)).all()
    arrays: dict[str, dict[str, np.ndarray]] = {}
    wanted = [r.id for r in rows if any(abs(r.speed_kmh - v) <= 1e-6 for v in speeds)]
    for i in range(0, len(wanted), 500):
        q = select(SampleArray).where(SampleArray.sample_id.in_(wanted[i:i + 500]))
        for a in s.scalars(q):
            arrays.setdefault(a.sample_id, {})[a.name] = unpack(a.dtype, a.shape, a.codec, a.data)
    return [studies.Sample(chunk=r.chunk, point=r.point, speed_kmh=r.speed_kmh, kind=r.kind, status=r.status,
                           error=r.error, maxima=dict(r.maxima), histories=arrays.get(r.id, {}), extras=dict(r.extras))
            for r in rows]


def write_result(s: Session, job: Job, results: dict[str, Any], irregularity: dict[str, Any] | None) -> None:
    """The results document of a job (the reduce output and the track profile), stored once with its SHA-256."""
    body = canonical_json({"job_id": job.id, "kind": job.kind, "case_hash": job.case_hash,
                           "solver_version": job.solver_version, "provenance": job.provenance, "results": results,
                           "irregularity": irregularity})
    s.add(ResultRow(job_id=job.id, body=body, checksum=sha256(body)))


def read_result(s: Session, job_id: str) -> dict[str, Any] | None:
    """The job's results document, verified against its checksum (``IntegrityError`` if it does not match)."""
    row = s.get(ResultRow, job_id)
    if row is None:
        return None
    if sha256(row.body) != row.checksum:
        raise IntegrityError(f"the stored results of job {job_id} fail their checksum")
    return json.loads(row.body)
