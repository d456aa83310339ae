"""Is the default discretisation converged? Paper-case maxima when one setting is refined.

Doubles the rail, slab and bridge mode counts, halves dt, lengthens the approach, and prints
the change of every maximum against the defaults (issue 2 asks for < 1 %).

    python benchmarks/convergence.py [--speed 340] [--smooth]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import solver  # noqa: E402
from solver.system import CoupledSystem  # noqa: E402
from _machine import machine, peak_rss_mb  # noqa: E402

KEYS = ("bridge_displacement_max", "bridge_acceleration_filtered_max", "bridge_acceleration_max",
        "carbody_acceleration_max", "wheel_force_max")


def refined(case: solver.Case) -> dict[str, solver.Case]:
    probe = CoupledSystem([case], 1.0)
    n_r, n_f = probe.n_r, probe.n_f
    tr, st = case.track, case.settings
    return {
        "rail modes x2 (cap N_f)": case.model_copy(update={"track": tr.model_copy(update={"rail_modes": min(2 * n_r, n_f)})}),
        "slab modes x2": case.model_copy(update={"track": tr.model_copy(update={"slab_modes": 2 * tr.slab_modes})}),
        "bridge modes x2": case.model_copy(update={"bridges": [b.model_copy(update={"modes": 2 * b.modes})
                                                                for b in case.bridges]}),
        "dt / 2": case.model_copy(update={"settings": st.model_copy(update={"dt": st.dt / 2, "output_decimation": 2 * st.output_decimation})}),
        "approach x2": case.model_copy(update={"settings": st.model_copy(update={"approach_length": 2 * st.approach_length})}),
    }


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--speed", type=float, default=340.0)
    ap.add_argument("--smooth", action="store_true", help="no irregularity")
    args = ap.parse_args()
    case = solver.paper_case(irregularity=not args.smooth)
    print(f"machine: {machine()}\ncase: {case.name}, {args.speed:g} km/h, irregularity {'off' if args.smooth else 'on'}")
    t = time.perf_counter()
    base = solver.simulate(case, args.speed).maxima()
    print(f"{'variant':16s} " + " ".join(f"{k[:-4]:>26s}" for k in KEYS) + "   wall [s]")
    print(f"{'default':16s} " + " ".join(f"{base[k]:26.5g}" for k in KEYS) + f"   {time.perf_counter() - t:8.1f}")
    for name, variant in refined(case).items():
        t = time.perf_counter()
        m = solver.simulate(variant, args.speed).maxima()
        changes = " ".join(f"{100 * (m[k] - base[k]) / base[k]:+25.2f}%" for k in KEYS)
        print(f"{name:16s} {changes}   {time.perf_counter() - t:8.1f}")
    print(f"peak RSS: {peak_rss_mb():.0f} MiB")


if __name__ == "__main__":
    main()
