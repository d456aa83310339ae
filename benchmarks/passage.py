"""Wall time of one paper-case passage and of a batch of parameter samples at one speed.

    python benchmarks/passage.py            # paper case, 340 km/h, dt = 1e-4 s, irregularity on
    python benchmarks/passage.py --batch 16 # also S = 16 samples in one integration
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import numpy as np  # noqa: E402

import solver  # noqa: E402
from solver.system import CoupledSystem  # noqa: E402
from _machine import machine, peak_rss_mb  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--speed", type=float, default=340.0)
    ap.add_argument("--batch", type=int, default=16, help="samples in the batched run (0 = skip)")
    ap.add_argument("--case", default="paper")
    args = ap.parse_args()
    case = solver.builtin_case(args.case)
    sysm = CoupledSystem([case], args.speed / 3.6)
    print(f"machine: {machine()}")
    print(f"case: {case.name}; DOFs {sysm.blocks.n} (rail modes {sysm.n_r}, fasteners {sysm.n_f}, slab DOFs "
          f"{sysm.slab_dofs.stop - sysm.slab_dofs.start}, span DOFs {sysm.span_dofs.stop - sysm.span_dofs.start}, "
          f"vehicle DOFs {sysm.n_vehicle_dofs}), axles {sysm.n_axles}, rail {sysm.layout.rail_length:.1f} m")
    solver.simulate(solver.builtin_case("small"), args.speed)  # load the compiled kernel
    t = time.perf_counter()
    resp = solver.simulate(case, args.speed)
    wall = time.perf_counter() - t
    print(f"single passage at {args.speed:g} km/h: {wall:.2f} s, {resp.n_steps} steps of {resp.dt:g} s, "
          f"{1e6 * wall / resp.n_steps:.1f} us per step (includes static start and stability check)")
    if args.batch:
        rng = np.random.default_rng(0)
        cases = [case.with_values({"track.pad_stiffness": 5e7 * (1 + 0.35 * rng.standard_normal() / 3),
                                   "bridges[*].elastic_modulus": 3.45e10 * (1 + 0.25 * rng.standard_normal() / 3)})
                 for _ in range(args.batch)]
        t = time.perf_counter()
        solver.simulate_batch(cases, args.speed)
        wall_b = time.perf_counter() - t
        print(f"batched: {args.batch} samples in {wall_b:.1f} s = {wall_b / args.batch:.2f} s per passage, "
              f"{args.batch / wall_b:.2f} passages/s on one core, {1e6 * wall_b / resp.n_steps / args.batch:.1f} us "
              "per sample-step")
    print(f"peak RSS: {peak_rss_mb():.0f} MiB")


if __name__ == "__main__":
    main()
