"""Running the API with uvicorn: in the foreground (``tsb serve``) or in a background thread (``tsb demo``)."""

from __future__ import annotations

import socket
import threading
import time

import uvicorn

from .config import Settings
from .main import create_app


def run(settings: Settings, host: str, port: int) -> None:
    """Serve until interrupted (Ctrl-C closes the local pool and the store)."""
    uvicorn.run(create_app(settings), host=host, port=port, log_level="info")


def free_port(host: str = "127.0.0.1") -> int:
    with socket.socket() as s:
        s.bind((host, 0))
        return s.getsockname()[1]


class BackgroundServer:
    """The API on a loopback port in a thread; ``stop()`` shuts it down cleanly."""

    def __init__(self, settings: Settings, host: str = "127.0.0.1", port: int | None = None):
        self.host, self.port = host, port or free_port(host)
        self.app = create_app(settings)
        self.server = uvicorn.Server(uvicorn.Config(self.app, host=self.host, port=self.port, log_level="warning"))
        self.thread = threading.Thread(target=self.server.run, name="tsb-api", daemon=True)

    @property
    def url(self) -> str:
        return f"http://{self.host}:{self.port}"

    def start(self, timeout_s: float = 60.0) -> "BackgroundServer":
        self.thread.start()
        deadline = time.monotonic() + timeout_s
        while not self.server.started:
            if not self.thread.is_alive() or time.monotonic() > deadline:
                raise RuntimeError("the API server did not start")
            time.sleep(0.05)
        return self

    def stop(self) -> None:
        self.server.should_exit = True
        self.thread.join(timeout=60)
