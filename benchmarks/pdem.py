"""PDEM solver benchmark: 144 points x 5 000 time steps x 400-cell grid.

Run: .venv/bin/python benchmarks/pdem.py
Prints wall time, peak memory and the machine.  Target (brief): <= 10 s.
"""

from __future__ import annotations

import os
import platform
import resource
import time
import tracemalloc

import numpy as np

from solver.stochastic import pdem_density, pdem_statistics

N_POINTS, N_STEPS, N_GRID = 144, 5000, 400


def main() -> None:
    rng = np.random.default_rng(0)
    amp = rng.normal(1.0, 0.1, N_POINTS)
    omega = 2 * np.pi * rng.uniform(0.4, 0.6, N_POINTS)
    t = np.linspace(0.0, 5.0, N_STEPS + 1)
    x = amp[:, None] * np.sin(omega[:, None] * t[None, :])
    prob = np.full(N_POINTS, 1.0 / N_POINTS)
    lim = 1.1 * np.abs(x).max()
    grid = np.linspace(-lim, lim, N_GRID)

    t0 = time.perf_counter()
    p = pdem_density(t, x, prob, grid)
    wall = time.perf_counter() - t0
    # second run under tracemalloc for the allocation peak (tracing slows it down)
    tracemalloc.start()
    pdem_density(t, x, prob, grid)
    _, peak_py = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    stats = pdem_statistics(grid, p)
    rss_kib = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss

    print(f"case: {N_POINTS} points x {N_STEPS} steps x {N_GRID} cells, output {p.shape}")
    print(f"wall time (untraced run): {wall:.2f} s")
    print(f"peak traced (numpy) memory: {peak_py / 2**20:.1f} MiB; process max RSS: {rss_kib / 1024:.1f} MiB")
    print(f"mass range: {stats.mass.min():.9f} .. {stats.mass.max():.9f}")
    print(f"machine: {platform.platform()}, {platform.processor() or platform.machine()}, "
          f"{os.cpu_count()} CPUs, Python {platform.python_version()}, numpy {np.__version__}")


if __name__ == "__main__":
    main()
