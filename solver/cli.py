"""Solver commands of the ``tsb`` CLI: simulate, sweep, resonance (no web stack needed).

``CASE`` is a path to a case JSON file or the name of a built-in case (``paper``, ``small``,
``hslm-a1`` …). ``python -m solver`` runs these commands alone.
"""

from __future__ import annotations

import argparse
import csv
import json
import sys
from pathlib import Path

import numpy as np

from .case import Case
from .presets import BUILTIN_CASES, builtin_case
from .resonance import resonance_speeds
from .simulate import simulate


def load_case(ref: str) -> Case:
    """A case from a JSON file, or a built-in case by name."""
    path = Path(ref)
    if path.is_file():
        return Case.model_validate_json(path.read_text())
    if ref.lower() in BUILTIN_CASES:
        return builtin_case(ref)
    raise SystemExit(f"CASE {ref!r} is neither a file nor a built-in case ({', '.join(sorted(BUILTIN_CASES))})")


class ProgressBar:
    """A one-line text progress bar on stderr."""

    def __init__(self, label: str, width: int = 30):
        self.label, self.width = label, width

    def __call__(self, done: int, total: int) -> None:
        frac = done / total if total else 1.0
        bar = "#" * int(frac * self.width)
        end = "\n" if done >= total else ""
        sys.stderr.write(f"\r{self.label} [{bar:<{self.width}}] {100 * frac:5.1f} %{end}")
        sys.stderr.flush()


def _print_maxima(m: dict) -> None:
    units = {"bridge_displacement_max": ("mm", 1e3), "wheel_force_max": ("kN", 1e-3), "wheel_force_min": ("kN", 1e-3)}
    for key, value in m.items():
        unit, factor = units.get(key, ("m/s^2" if "acceleration" in key else "", 1.0))
        print(f"  {key:36s} {value * factor:12.4f} {unit}")


def cmd_simulate(args: argparse.Namespace) -> int:
    case = load_case(args.case)
    resp = simulate(case, args.speed, progress=None if args.quiet else ProgressBar(f"{args.speed:g} km/h"))
    print(f"{case.name} at {args.speed:g} km/h ({resp.n_steps} steps of {resp.dt:g} s)")
    _print_maxima(resp.maxima())
    for c in resp.code_checks():
        print(f"  {'PASS' if c['passed'] else 'FAIL'} {c['name']}: {c['value']:.3f} <= {c['limit']} {c['unit']} "
              f"(margin {100 * c['margin']:.0f} %)")
    if args.out:
        Path(args.out).write_text(json.dumps(resp.to_dict(histories=not args.no_histories)))
        print(f"wrote {args.out}")
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    case = load_case(args.case)
    speeds = np.arange(args.from_kmh, args.to_kmh + 0.5 * args.step, args.step)
    bar = None if args.quiet else ProgressBar("sweep")
    rows = []
    for i, v in enumerate(speeds):
        rows.append(simulate(case, float(v)).maxima())
        if bar:
            bar(i + 1, len(speeds))
    keys = list(rows[0])
    keys.insert(0, keys.pop(keys.index("speed_kmh")))
    out = open(args.out, "w", newline="") if args.out else sys.stdout
    writer = csv.DictWriter(out, fieldnames=keys)
    writer.writeheader()
    writer.writerows(rows)
    if args.out:
        out.close()
        print(f"wrote {args.out}")
    return 0


def cmd_resonance(args: argparse.Namespace) -> int:
    rows = resonance_speeds(load_case(args.case))
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print(f"{'kind':26s} {'label':28s} {'f [Hz]':>9s} {'v [km/h]':>9s}  source")
    for r in rows:
        print(f"{r['kind']:26s} {r['label']:28s} {r['frequency_hz']:9.3f} {r['speed_kmh']:9.1f}  {r['equation']}")
    return 0


def add_solver_commands(sub: argparse._SubParsersAction) -> None:
    """Register ``simulate``, ``sweep`` and ``resonance`` on a subparsers object."""
    p = sub.add_parser("simulate", help="one passage at one speed")
    p.add_argument("case", help="case JSON file or built-in case name")
    p.add_argument("--speed", type=float, required=True, help="train speed [km/h]")
    p.add_argument("--out", help="write the result (maxima, checks, histories) as JSON")
    p.add_argument("--no-histories", action="store_true", help="leave the time histories out of --out")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_simulate)
    p = sub.add_parser("sweep", help="maxima over a speed range (CSV)")
    p.add_argument("case")
    p.add_argument("--from", dest="from_kmh", type=float, required=True)
    p.add_argument("--to", dest="to_kmh", type=float, required=True)
    p.add_argument("--step", type=float, default=10.0)
    p.add_argument("--out", help="CSV file (default: stdout)")
    p.add_argument("--quiet", action="store_true")
    p.set_defaults(func=cmd_sweep)
    p = sub.add_parser("resonance", help="resonance and cancellation speeds (paper Table 3)")
    p.add_argument("case")
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_resonance)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(prog="python -m solver", description=__doc__)
    add_solver_commands(parser.add_subparsers(dest="command", required=True))
    args = parser.parse_args(argv)
    return args.func(args)
