"""The ``tsb`` command: run the service, submit jobs and fetch results (plus the solver's own commands)."""

from __future__ import annotations

import argparse
import json
import os
import sys
from pathlib import Path
from typing import Any, Sequence

from solver.cli import add_solver_commands

from .client import ApiError, Client

DEFAULT_URL = "http://127.0.0.1:8000"


def _client(args: argparse.Namespace) -> Client:
    if not args.key:
        raise SystemExit("an API key is needed: --key or TSB_API_KEY (tsb bootstrap prints the first one)")
    return Client(args.url, args.key)


def _read_json(path: str) -> Any:
    return json.loads(Path(path).read_text())


def _speed_list(text: str) -> list[float]:
    return [float(v) for v in text.split(",") if v.strip()]


def _sweep(text: str) -> dict[str, float]:
    try:
        lo, hi, step = (float(v) for v in text.split(":"))
    except ValueError:
        raise argparse.ArgumentTypeError("--sweep FROM:TO:STEP in km/h, e.g. 200:400:10") from None
    return {"from_kmh": lo, "to_kmh": hi, "step_kmh": step}


def analysis_from(args: argparse.Namespace) -> dict[str, Any]:
    """The analysis of ``--analysis FILE``, ``--speeds`` or ``--sweep`` (deterministic)."""
    if args.analysis:
        return _read_json(args.analysis)
    if args.speeds:
        return {"kind": "deterministic", "speeds_kmh": args.speeds}
    if args.sweep:
        return {"kind": "deterministic", "sweep": args.sweep}
    raise SystemExit("give --analysis FILE, --speeds V1,V2,… or --sweep FROM:TO:STEP")


def case_source(args: argparse.Namespace) -> dict[str, Any]:
    """``case`` from CASE.json (a case, or {"builtin": …} / {"case_id": …}), or ``--builtin``."""
    if args.builtin:
        return {"builtin": args.builtin}
    if not args.case:
        raise SystemExit("give CASE.json or --builtin NAME")
    data = _read_json(args.case)
    return data if isinstance(data, dict) and ({"builtin", "case_id", "case"} & data.keys()) else {"case": data}


def progress_bar(job: dict[str, Any], width: int = 30) -> None:
    p = job["progress"]
    filled = int(width * p["percent"] / 100)
    sys.stderr.write(f"\r{job['id'][:8]} {job['state']:<9} [{'#' * filled}{'.' * (width - filled)}] "
                     f"{p['percent']:5.1f} %  {p['done']}/{p['total']} passages")
    if job["state"] in ("succeeded", "failed", "cancelled"):
        sys.stderr.write("\n")
    sys.stderr.flush()


def cmd_submit(args: argparse.Namespace) -> int:
    with _client(args) as c:
        job = c.submit(analysis_from(args), idempotency_key=args.idempotency_key, project_id=args.project,
                       **case_source(args))
        print(job["id"] + (" (reused a finished job with the same inputs)" if job.get("reused") else ""))
        if args.wait:
            job = c.wait(job["id"], on_progress=progress_bar)
            if job["state"] != "succeeded":
                print(f"job {job['state']}: {job['error']}", file=sys.stderr)
                return 1
    return 0


def cmd_status(args: argparse.Namespace) -> int:
    with _client(args) as c:
        if args.job:
            print(json.dumps(c.job(args.job), indent=2))
            return 0
        page = c.jobs(state=args.state, project_id=args.project, limit=args.limit)
        for j in page["items"]:
            print(f"{j['id']}  {j['state']:<9} {j['kind']:<13} {j['progress']['percent']:5.1f} %  "
                  f"{j['timings']['created_at']}")
    return 0


def cmd_results(args: argparse.Namespace) -> int:
    with _client(args) as c:
        text = c.results_csv(args.job) if args.csv else json.dumps(c.results(args.job), indent=2)
    if args.output:
        Path(args.output).write_text(text)
    else:
        print(text)
    return 0


def cmd_plot(args: argparse.Namespace) -> int:
    fmt = args.format or ("svg" if args.output.endswith(".svg") else "png")
    with _client(args) as c:
        Path(args.output).write_bytes(c.plot(args.job, args.kind, fmt, speed=args.speed, response=args.response))
    print(args.output)
    return 0


def cmd_cancel(args: argparse.Namespace) -> int:
    with _client(args) as c:
        print(c.cancel(args.job)["state"])
    return 0


def _settings(args: argparse.Namespace):  # type: ignore[no-untyped-def]
    from .config import load_settings

    cfg = load_settings()
    return cfg.with_(local_workers=args.workers) if getattr(args, "workers", None) else cfg


def cmd_serve(args: argparse.Namespace) -> int:
    from .serve import run

    run(_settings(args), args.host, args.port)
    return 0


def cmd_worker(args: argparse.Namespace) -> int:
    from worker.celery_app import celery_app

    argv = ["worker", "-Q", _settings(args).queue, "--loglevel", args.loglevel, "--without-gossip", "--without-mingle"]
    if args.concurrency:
        argv += ["--concurrency", str(args.concurrency)]
    celery_app.worker_main(argv)
    return 0


def cmd_migrate(args: argparse.Namespace) -> int:
    from .migrate import upgrade

    upgrade(_settings(args).database_url)
    print("database is at the newest schema")
    return 0


def cmd_bootstrap(args: argparse.Namespace) -> int:
    from .accounts import bootstrap

    created = bootstrap(_settings(args).database_url, args.team)
    print(f"team {created.team.name} ({created.team.id}), administrator")
    print("API key (shown once, store it now):")
    print(created.key.token)
    return 0


def cmd_demo(args: argparse.Namespace) -> int:
    from .demo import run_demo

    return run_demo(_settings(args), args.builtin, args.sweep, Path(args.output))


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="tsb", description="train–slab track–bridge dynamics as a service")
    p.add_argument("--url", default=os.environ.get("TSB_URL", DEFAULT_URL), help="API base URL (TSB_URL)")
    p.add_argument("--key", default=os.environ.get("TSB_API_KEY"), help="team API key (TSB_API_KEY)")
    sub = p.add_subparsers(dest="command", required=True)

    s = sub.add_parser("serve", help="API + local workers (embedded default: SQLite, process pool)")
    s.add_argument("--host", default="127.0.0.1")
    s.add_argument("--port", type=int, default=8000)
    s.add_argument("--workers", type=int, help="local worker processes (TSB_LOCAL_WORKERS)")
    s.set_defaults(func=cmd_serve)

    s = sub.add_parser("worker", help="a Celery worker on TSB_BROKER_URL")
    s.add_argument("--concurrency", type=int)
    s.add_argument("--loglevel", default="INFO")
    s.set_defaults(func=cmd_worker)

    sub.add_parser("migrate", help="create / upgrade the database schema").set_defaults(func=cmd_migrate)

    s = sub.add_parser("bootstrap", help="create the first (administrator) team and print its key once")
    s.add_argument("--team", default="admin")
    s.set_defaults(func=cmd_bootstrap)

    s = sub.add_parser("demo", help="start the embedded service, run the paper's deterministic sweep, write plots")
    s.add_argument("--builtin", default="paper", help="built-in case (paper, small, hslm-a1, …)")
    s.add_argument("--sweep", type=_sweep, default=_sweep("200:400:10"), help="FROM:TO:STEP km/h")
    s.add_argument("--workers", type=int)
    s.add_argument("-o", "--output", default="tsb-data/demo", help="folder for the plots and CSV")
    s.set_defaults(func=cmd_demo)

    s = sub.add_parser("submit", help="submit a job")
    s.add_argument("case", nargs="?", help="CASE.json: a case, or {\"builtin\": NAME} / {\"case_id\": ID}")
    s.add_argument("--builtin", help="a built-in case instead of CASE.json")
    s.add_argument("--analysis", help="ANALYSIS.json")
    s.add_argument("--speeds", type=_speed_list, help="deterministic speeds, km/h: 200,250,300")
    s.add_argument("--sweep", type=_sweep, help="deterministic sweep FROM:TO:STEP km/h")
    s.add_argument("--project")
    s.add_argument("--idempotency-key")
    s.add_argument("--wait", action="store_true", help="show progress until the job finishes")
    s.set_defaults(func=cmd_submit)

    s = sub.add_parser("status", help="one job's status, or the team's jobs")
    s.add_argument("job", nargs="?")
    s.add_argument("--state")
    s.add_argument("--project")
    s.add_argument("--limit", type=int, default=20)
    s.set_defaults(func=cmd_status)

    s = sub.add_parser("results", help="a job's results (JSON, or --csv tables)")
    s.add_argument("job")
    s.add_argument("--csv", action="store_true")
    s.add_argument("-o", "--output")
    s.set_defaults(func=cmd_results)

    s = sub.add_parser("plot", help="write a job's figure: tsb plot JOB KIND -o file.png")
    s.add_argument("job")
    s.add_argument("kind", help="irregularity, speed-response, time-histories, spectrum, pdf, random-resonance, "
                                "screening, extreme-cdf")
    s.add_argument("-o", "--output", required=True)
    s.add_argument("--format", choices=["png", "svg"])
    s.add_argument("--speed", type=float)
    s.add_argument("--response")
    s.set_defaults(func=cmd_plot)

    s = sub.add_parser("cancel", help="cancel a job")
    s.add_argument("job")
    s.set_defaults(func=cmd_cancel)

    add_solver_commands(sub)  # simulate, sweep, resonance: the solver alone, no service needed
    return p


def main(argv: Sequence[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except ApiError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
