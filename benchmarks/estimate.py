"""cases:validate's run-time estimate (solver.study.cost.run_time_s) against the measured time.

The paper sweep (examples/paper-deterministic.json, 200-400 km/h every 10 km/h) and a paper
study (the paper case, GLP points, random resonance; --quick: 8 points, 1 speed), every chunk run
one after the other in this process, as one worker runs them. The estimate is one core's time, so
it is compared with this process's CPU time (on a loaded machine wall time is CPU time times the
share of a core the process got; both are printed, with the load average).

Run: .venv/bin/python benchmarks/estimate.py [--quick]
"""

from __future__ import annotations

import argparse
import json
import os
import time
from pathlib import Path

import solver
from solver import study as st

from _machine import machine, peak_rss_mb

EXAMPLES = Path(__file__).resolve().parent.parent / "examples"


def _measure(name: str, case: solver.Case, analysis) -> None:
    plan = st.plan(case, analysis)
    n_dof = solver.check_stability(case, 300.0).n_dof_integrated  # as cases:validate prices a step
    estimate = st.run_time_s(case, plan, n_dof)
    t, c0 = time.perf_counter(), time.process_time()
    for chunk in plan.chunks:
        st.run_chunk(case, analysis, plan, chunk)
    wall, cpu = time.perf_counter() - t, time.process_time() - c0
    print(f"{name}: {len(plan.chunks)} chunks, {plan.n_samples} passages; estimate {estimate:.1f} s, measured "
          f"{cpu:.1f} s CPU ({wall:.1f} s wall, load average {os.getloadavg()[0]:.1f}); "
          f"estimate / CPU = {estimate / cpu:.2f}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="sweep every 50 km/h; study of 8 points at 340 km/h")
    args = ap.parse_args()
    print(f"machine: {machine()}")
    solver.simulate(solver.builtin_case("small"), 300.0)  # load the compiled kernel
    sweep = json.loads((EXAMPLES / "paper-deterministic.json").read_text())
    case = solver.Case.model_validate(sweep["case"]) if "case" in sweep else solver.builtin_case("paper")
    step = 50 if args.quick else sweep["sweep"]["step_kmh"]
    _measure("paper sweep", case, st.DeterministicAnalysis(speeds_kmh=[float(v) for v in range(200, 401, step)]))
    n_points, speeds = (8, [340.0]) if args.quick else (16, [330.0, 340.0])
    _measure("paper study", case, st.StochasticAnalysis(n_points=n_points, speeds_kmh=speeds, pdf_speeds_kmh=[340.0],
                                                        pdf_skip_s=0.2, block_size=8))
    print(f"peak RSS: {peak_rss_mb():.0f} MiB")


if __name__ == "__main__":
    main()
