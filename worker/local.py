"""The embedded dispatcher: a local process pool running the very same task functions as Celery."""

from __future__ import annotations

import logging
import multiprocessing
import threading
from concurrent.futures import Future, ProcessPoolExecutor
from concurrent.futures.process import BrokenProcessPool

from app.config import load_settings
from app.db import Database

from . import runtime, tasks
from .liveness import ChildBeater

log = logging.getLogger("tsb.worker")

# a task whose child died this many times in a row is left to resume_unfinished / the reaper (a task that
# crashes its process every time must not respawn pools forever); run_chunk also counts its own attempts
MAX_CRASH_RETRIES = 3


class LocalDispatcher:
    """Runs worker.tasks in ``workers`` spawned processes; follow-up tasks are queued on the same pool.

    A child that dies (SIGKILL, out of memory, a crash in native code) breaks a ``ProcessPoolExecutor``
    for good: every task in it fails with ``BrokenProcessPool``. The dispatcher then replaces the pool
    and submits each of those tasks again (every task is idempotent, see worker.tasks).
    """

    def __init__(self, database_url: str, workers: int = 1):
        self._database_url, self._workers = database_url, workers
        self._pool = self._new_pool()
        self._lock = threading.Lock()
        self._closed = False
        heartbeat_s = load_settings().chunk_heartbeat_s
        # the children's chunks beat from here too, however long one solver block holds their GIL
        self._beater = ChildBeater(Database(database_url), heartbeat_s).start() if heartbeat_s > 0 else None

    def _new_pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(max_workers=self._workers, mp_context=multiprocessing.get_context("spawn"),
                                   initializer=runtime.init_process, initargs=(self._database_url,))

    def submit(self, task_name: str, *ids: str) -> None:
        if task_name not in tasks.TASKS:
            raise KeyError(f"unknown task {task_name!r}")
        self._submit(task_name, ids, 0)

    def _submit(self, task_name: str, ids: tuple[str, ...], crashes: int) -> None:
        with self._lock:
            if self._closed:
                raise RuntimeError("the local dispatcher is closed")
            pool = self._pool
            try:
                future = pool.submit(tasks.execute, task_name, ids)
            except BrokenProcessPool:
                pool = self._replace(pool)
                future = pool.submit(tasks.execute, task_name, ids)
        future.add_done_callback(lambda f: self._follow(f, pool, task_name, ids, crashes))

    def _replace(self, broken: ProcessPoolExecutor) -> ProcessPoolExecutor:
        """A fresh pool in place of ``broken`` (once, however many of its tasks report it); call with the lock."""
        if self._pool is broken:
            log.warning("a local worker process died: replacing the process pool")
            broken.shutdown(wait=False, cancel_futures=True)
            self._pool = self._new_pool()
        return self._pool

    def _follow(self, future: Future, pool: ProcessPoolExecutor, task_name: str, ids: tuple[str, ...],
                crashes: int) -> None:
        if future.cancelled():
            return
        exc = future.exception()
        if isinstance(exc, BrokenProcessPool):
            with self._lock:
                if self._closed:
                    return
                self._replace(pool)
            if crashes + 1 >= MAX_CRASH_RETRIES:
                log.error("local task %s%s lost its process %d times; left to the reaper", task_name, ids,
                          crashes + 1)
                return
            try:
                self._submit(task_name, ids, crashes + 1)
            except RuntimeError:
                pass  # shutting down: resume_unfinished picks it up next start
            return
        if exc is not None:
            log.error("local task failed: %r", exc)
            return
        for name, *follow_ids in future.result():
            try:
                self.submit(name, *follow_ids)
            except RuntimeError:
                return  # shutting down: the store keeps the state, resume_unfinished picks it up next start

    def ping(self) -> bool:
        return not self._closed

    def close(self) -> None:
        with self._lock:
            self._closed = True
            pool = self._pool
        pool.shutdown(wait=True, cancel_futures=True)
        if self._beater is not None:
            self._beater.stop()
            self._beater.db.dispose()
