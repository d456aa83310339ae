"""The task functions: ids in, solver calls and store writes out, follow-up tasks returned.

``plan_job`` fans a job out into chunks, ``run_chunk`` integrates one chunk and writes its
samples in one transaction, and the chunk that completes the job's counter returns
``reduce_job``, which writes the results. Every function may be delivered more than once.
"""

from __future__ import annotations

import logging
import time
from typing import Callable

import numpy as np
from sqlalchemy import select

import solver
from solver import studies
from solver.passage import build_profile
from solver.signals import decimate_uniform
from solver.simulate import KMH
from solver.system import CoupledSystem

from app import store
from app.models import Chunk, Job, utcnow

from . import runtime
from .dispatch import FollowUp

log = logging.getLogger("tsb.worker")

PLAN, CHUNK, REDUCE = "tsb.plan_job", "tsb.run_chunk", "tsb.reduce_job"
CANCEL_POLL_S = 0.5


def plan_job(job_id: str) -> list[FollowUp]:
    """Create the job's chunk rows once (state queued → running) and queue every chunk not yet done."""
    db = runtime.database()
    with db.transaction() as s:
        job = store.lock_job(s, job_id)
        if job is None or job.state not in ("queued", "running"):
            return []
        if job.state == "queued":
            case, analysis = store.job_inputs(s, job)
            try:
                chunks = studies.plan(case, analysis)
            except (ValueError, solver.SolverError) as exc:
                store.finish_job(job, "failed", f"planning failed: {exc}")
                return []
            store.add_chunks(s, job, chunks)
            job.state, job.started_at = "running", utcnow()
        pending = s.scalars(select(Chunk.id).where(Chunk.job_id == job_id, Chunk.state != "done")
                            .order_by(Chunk.index)).all()
        if not pending and job.chunks_done == job.chunks_total:
            job.state, job.reduce_started_at = "reducing", utcnow()
            return [(REDUCE, job_id)]
    return [(CHUNK, cid) for cid in pending]


class _CancelCheck:
    """``should_stop`` for the solver: true once the job is cancelled or gone (polled at most every 0.5 s)."""

    def __init__(self, job_id: str):
        self.job_id, self._next, self._stop = job_id, 0.0, False

    def __call__(self, *_: object) -> bool:
        now = time.monotonic()
        if not self._stop and now >= self._next:
            self._next = now + CANCEL_POLL_S
            with runtime.database().transaction() as s:
                self._stop = s.scalar(select(Job.state).where(Job.id == self.job_id)) != "running"
        return self._stop


def run_chunk(chunk_id: str) -> list[FollowUp]:
    """Integrate one chunk; write its samples and bump the job's completion counter in one transaction."""
    db = runtime.database()
    with db.transaction() as s:
        chunk = s.get(Chunk, chunk_id)
        job = s.get(Job, chunk.job_id) if chunk is not None else None
        if chunk is None or job is None or job.state != "running" or chunk.state == "done":
            return []
        chunk.state, chunk.attempts, chunk.started_at = "running", chunk.attempts + 1, utcnow()
        case, analysis = store.job_inputs(s, job)
        spec, job_id, index = dict(chunk.spec), job.id, chunk.index
    stop = _CancelCheck(job_id)
    try:
        samples = studies.run_chunk(case, analysis, studies.Chunk.from_dict(spec), should_stop=stop)
    except solver.Cancelled:
        return []
    except Exception as exc:  # noqa: BLE001 - anything else fails the job with its reason
        log.exception("chunk %s of job %s failed", index, job_id)
        _fail(job_id, f"chunk {index} failed: {type(exc).__name__}: {exc}")
        return []
    if stop():
        return []
    with db.transaction() as s:
        job = store.lock_job(s, job_id)
        chunk = s.get(Chunk, chunk_id)
        if job is None or chunk is None or job.state != "running" or chunk.state == "done":
            return []
        store.add_samples(s, job, samples)
        chunk.state, chunk.finished_at = "done", utcnow()
        job.chunks_done += 1
        job.samples_done += len(samples)
        job.samples_failed += sum(1 for x in samples if x.status != "ok")
        if job.chunks_done < job.chunks_total:
            return []
        job.state, job.reduce_started_at = "reducing", utcnow()
    return [(REDUCE, job_id)]


def reduce_job(job_id: str) -> list[FollowUp]:
    """Reduce the stored samples into the results document; the job succeeds or fails with the reason."""
    db = runtime.database()
    with db.transaction() as s:
        job = s.get(Job, job_id)
        if job is None or job.state != "reducing":
            return []
        case, analysis = store.job_inputs(s, job)
        samples = store.load_samples(s, job_id, store.history_speeds(analysis))
    try:
        tables = studies.reduce(case, analysis, samples)
        profile = track_profile(studies.mean_case(case, analysis), analysis.speeds()[0])
    except ValueError as exc:
        _fail(job_id, f"reduce refused: {exc}")
        return []
    except Exception as exc:  # noqa: BLE001
        log.exception("reduce of job %s failed", job_id)
        _fail(job_id, f"reduce failed: {type(exc).__name__}: {exc}")
        return []
    with db.transaction() as s:
        job = store.lock_job(s, job_id)
        if job is None or job.state != "reducing":
            return []
        store.write_result(s, job, tables, profile)
        store.finish_job(job, "succeeded")
    return []


def track_profile(case: solver.Case, speed_kmh: float, max_points: int = 4000) -> dict | None:
    """The irregularity the passages ran over (paper Fig. 3), peak-preserving downsampled for the results."""
    irr = case.irregularity
    if irr.kind == "none":
        return None
    profile = build_profile(case, CoupledSystem([case], speed_kmh * KMH))
    x, z, factor = decimate_uniform(profile.x, profile.z, max_points)
    return {"kind": irr.kind, "spectrum": irr.spectrum if irr.kind == "spectrum" else None,
            "wavelength_min": irr.wavelength_min, "wavelength_max": irr.wavelength_max, "seed": irr.seed,
            "dx": float(profile.dx) * factor, "x": np.round(x, 4).tolist(), "z": z.tolist()}


def _fail(job_id: str, reason: str) -> None:
    with runtime.database().transaction() as s:
        job = store.lock_job(s, job_id)
        if job is not None and job.state in ("queued", "running", "reducing"):
            store.finish_job(job, "failed", reason)


TASKS: dict[str, Callable[[str], list[FollowUp]]] = {PLAN: plan_job, CHUNK: run_chunk, REDUCE: reduce_job}


def execute(task_name: str, ids: tuple[str, ...] | list[str]) -> list[FollowUp]:
    """Run one task by name (the entry point both dispatchers call)."""
    return TASKS[task_name](*ids)


def resume_unfinished() -> list[FollowUp]:
    """Tasks that carry every unfinished job on after a restart of the embedded service."""
    with runtime.database().transaction() as s:
        rows = s.execute(select(Job.id, Job.state).where(Job.state.in_(("queued", "running", "reducing")))).all()
    return [(REDUCE if state == "reducing" else PLAN, job_id) for job_id, state in rows]
