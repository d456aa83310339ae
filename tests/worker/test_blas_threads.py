"""A worker process runs one passage on one core: its BLAS keeps to one thread (worker.runtime.one_blas_thread)."""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor

from threadpoolctl import threadpool_info

from worker import runtime


def _blas_threads() -> list[int]:
    import numpy as np

    np.ones((200, 200)) @ np.ones((200, 200))  # load and use BLAS
    return [p["num_threads"] for p in threadpool_info() if p["user_api"] == "blas"]


def test_a_pool_process_runs_blas_on_one_thread(tmp_path):
    url = f"sqlite:///{tmp_path / 'store.db'}"
    with ProcessPoolExecutor(1, mp_context=multiprocessing.get_context("spawn"), initializer=runtime.init_process,
                             initargs=(url,)) as pool:
        threads = pool.submit(_blas_threads).result(timeout=120)
    assert threads and all(n == 1 for n in threads)
