"""The rail window (solver.rail_window) against the whole rail: every maximum, and the time.

    python benchmarks/rail_window.py                 # the cases below, default phase length
    python benchmarks/rail_window.py --phase-lengths 20 40 80 --quick   # the phase-length choice (paper, 340 and 400 km/h)

For each case and speed: one passage on rail windows (the default) and one on the whole rail
(settings.rail_window = false), wall and CPU time, the windows (phases, mean fastener count
against the whole rail's), and the relative change of every reported maximum (`Response.maxima`).
For scale, the paper rows also run the whole rail with one rail mode more (750 instead of 749):
the model's own sensitivity to its rail discretisation.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

import solver  # noqa: E402
import solver.rail_window as rw  # noqa: E402
from solver.system import CoupledSystem  # noqa: E402
from _machine import machine, peak_rss_mb  # noqa: E402

CASES = [("paper", 250.0, None), ("paper", 300.0, None), ("paper", 340.0, None), ("paper", 400.0, None),
         ("paper", 400.0, 1e-4), ("paper-smooth", 340.0, None), ("small", 300.0, None),
         ("hslm-a1 on slab track", 300.0, None)]


def _case(name: str, dt: float | None) -> solver.Case:
    if name == "hslm-a1 on slab track":  # EN 1991-2 HSLM-A1 as moving forces on the paper's rail
        case = solver.paper_case().model_copy(update={"name": name, "train": solver.presets.hslm_train(1)})
    else:
        case = solver.builtin_case(name)
    return case if dt is None else case.with_values({"settings.dt": dt})


def _timed(case: solver.Case, speed: float) -> tuple[solver.Response, float, float]:
    t, c = time.perf_counter(), time.process_time()
    resp = solver.simulate(case, speed)
    return resp, time.perf_counter() - t, time.process_time() - c


def _changes(a: dict, b: dict) -> dict[str, float]:
    return {k: abs(a[k] / b[k] - 1) for k in b if isinstance(b[k], float) and k != "speed_kmh" and b[k]}


def compare(name: str, speed: float, dt: float | None, extra_mode: bool) -> None:
    case = _case(name, dt)
    system = CoupledSystem([case], speed / 3.6)
    phases = rw.plan_phases(system, system.durations)
    win, t_win, c_win = _timed(case, speed)
    whole, t_whole, c_whole = _timed(case.with_values({"settings.rail_window": False}), speed)
    change = _changes(win.maxima(), whole.maxima())
    worst = max(change, key=change.get)
    # mean window over the passage's steps (phase p until the next one starts)
    starts = [p.t_start for p in phases] + [system.duration]
    mean_n = (sum(p.n * (starts[i + 1] - starts[i]) for i, p in enumerate(phases)) / system.duration
              if phases else system.n_f)
    print(f"{name} {speed:g} km/h dt {win.dt:g} s: {len(phases)} phases, mean {mean_n:.0f} of {system.n_f} fasteners; "
          f"window {t_win:.2f} s ({c_win:.2f} CPU), whole rail {t_whole:.2f} s ({c_whole:.2f} CPU), "
          f"{c_whole / c_win:.2f}x by CPU")
    print("    change: " + ", ".join(f"{k.replace('_max', '')} {100 * v:.4f} %" for k, v in change.items())
          + f"; worst {worst} {100 * change[worst]:.4f} %")
    if extra_mode and case.track is not None:
        n_r = CoupledSystem([case], speed / 3.6).n_r
        more = solver.simulate(case.with_values({"settings.rail_window": False, "track.rail_modes": n_r + 1}), speed)
        c2 = _changes(more.maxima(), whole.maxima())
        w2 = max(c2, key=c2.get)
        print(f"    whole rail, {n_r + 1} rail modes instead of {n_r}: worst {w2} {100 * c2[w2]:.4f} %")


def phase_lengths(lengths: list[float]) -> None:
    for speed in (340.0, 400.0):
        case = solver.builtin_case("paper")
        whole = solver.simulate(case.with_values({"settings.rail_window": False}), speed).maxima()
        for length in lengths:
            rw.PHASE_LENGTH_M = length
            resp, wall, cpu = _timed(case, speed)
            change = _changes(resp.maxima(), whole)
            worst = max(change, key=change.get)
            print(f"paper {speed:g} km/h, phase {length:g} m: {cpu:.2f} s CPU, worst {worst} {100 * change[worst]:.4f} %")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--phase-lengths", type=float, nargs="*", help="compare these phase lengths [m] instead")
    ap.add_argument("--quick", action="store_true", help="the paper rows only, without the extra-mode reference")
    args = ap.parse_args()
    print(f"machine: {machine()}; phase length {rw.PHASE_LENGTH_M:g} m, margin ≥ {rw.MIN_MARGIN_M:g} m")
    solver.simulate(solver.builtin_case("small"), 300.0)  # load the compiled kernel
    if args.phase_lengths:
        phase_lengths(args.phase_lengths)
    else:
        for name, speed, dt in CASES:
            if args.quick and name != "paper":
                continue
            compare(name, speed, dt, extra_mode=not args.quick and name == "paper" and speed in (340.0, 400.0))
    print(f"peak RSS: {peak_rss_mb():.0f} MiB")


if __name__ == "__main__":
    main()
