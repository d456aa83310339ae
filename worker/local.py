"""The embedded dispatcher: a local process pool running the very same task functions as Celery."""

from __future__ import annotations

import logging
import multiprocessing
import threading
from concurrent.futures import Future, ProcessPoolExecutor

from . import runtime, tasks

log = logging.getLogger("tsb.worker")


class LocalDispatcher:
    """Runs worker.tasks in ``workers`` spawned processes; follow-up tasks are queued on the same pool."""

    def __init__(self, database_url: str, workers: int = 1):
        self._pool = ProcessPoolExecutor(max_workers=workers, mp_context=multiprocessing.get_context("spawn"),
                                         initializer=runtime.configure, initargs=(database_url,))
        self._lock = threading.Lock()
        self._closed = False

    def submit(self, task_name: str, *ids: str) -> None:
        if task_name not in tasks.TASKS:
            raise KeyError(f"unknown task {task_name!r}")
        with self._lock:
            if self._closed:
                raise RuntimeError("the local dispatcher is closed")
            future = self._pool.submit(tasks.execute, task_name, ids)
        future.add_done_callback(self._follow)

    def _follow(self, future: Future) -> None:
        if future.cancelled():
            return
        exc = future.exception()
        if exc is not None:
            log.error("local task failed: %r", exc)
            return
        for name, *ids in future.result():
            try:
                self.submit(name, *ids)
            except RuntimeError:
                return  # shutting down: the store keeps the state, resume_unfinished picks it up next start

    def ping(self) -> bool:
        return not self._closed

    def close(self) -> None:
        with self._lock:
            self._closed = True
        self._pool.shutdown(wait=True, cancel_futures=True)
