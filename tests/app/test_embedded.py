"""The embedded default end to end through the CLI: bootstrap, serve (SQLite + local pool), submit --wait, results, plot."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import httpx

from app.serve import free_port


def _tsb(env: dict[str, str], *args: str, timeout: float = 180) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "app.cli", *args], env=env, capture_output=True, text=True,
                          timeout=timeout)


def test_embedded_service_through_the_cli(tmp_path: Path) -> None:
    port = free_port()
    env = {**os.environ, "TSB_DATABASE_URL": f"sqlite:///{tmp_path / 'tsb.db'}", "TSB_LOCAL_WORKERS": "1",
           "TSB_URL": f"http://127.0.0.1:{port}"}
    env.pop("TSB_DISPATCHER", None)
    boot = _tsb(env, "bootstrap", "--team", "embedded")
    assert boot.returncode == 0, boot.stderr
    env["TSB_API_KEY"] = boot.stdout.strip().splitlines()[-1]
    server = subprocess.Popen([sys.executable, "-m", "app.cli", "serve", "--port", str(port)], env=env,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 60
        while True:
            try:
                if httpx.get(f"{env['TSB_URL']}/readyz").status_code == 200:
                    break
            except httpx.TransportError:
                pass
            assert time.monotonic() < deadline and server.poll() is None, "tsb serve did not become ready"
            time.sleep(0.3)
        case = tmp_path / "case.json"
        case.write_text(json.dumps({"builtin": "small"}))
        sub = _tsb(env, "submit", str(case), "--speeds", "260,320", "--wait")
        assert sub.returncode == 0, sub.stderr
        job_id = sub.stdout.split()[0]
        assert "100.0 %" in sub.stderr and "2/2 passages" in sub.stderr
        status = _tsb(env, "status")
        assert job_id in status.stdout and "succeeded" in status.stdout
        csv = _tsb(env, "results", job_id, "--csv")
        assert csv.returncode == 0 and csv.stdout.startswith("# table: speed_response")
        assert len([line for line in csv.stdout.splitlines()[2:] if line.startswith(("0.", "1."))]) >= 2
        png = tmp_path / "speed.png"
        plot = _tsb(env, "plot", job_id, "speed-response", "-o", str(png))
        assert plot.returncode == 0 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
        bad = _tsb(env, "status", "nope")
        assert bad.returncode == 2 and "404" in bad.stderr
    finally:
        server.send_signal(signal.SIGINT)
        try:
            server.wait(timeout=60)
        except subprocess.TimeoutExpired:
            server.kill()
            server.wait()
    assert server.returncode == 0, server.stderr.read()[-2000:] if server.stderr else ""
