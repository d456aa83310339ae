"""The one dispatcher interface: ``submit(task_name, *ids)``; implementations in local.py and celery_app.py."""

from __future__ import annotations

from typing import Protocol

FollowUp = tuple[str, ...]  # (task_name, *ids): what a finished task asks to run next


class Dispatcher(Protocol):
    """Runs named task functions of worker.tasks somewhere, given only ids."""

    def submit(self, task_name: str, *ids: str) -> None:
        """Queue ``task_name(*ids)``; returns once the task is accepted for delivery."""

    def ping(self) -> bool:
        """True when tasks can be accepted now (the broker or pool is reachable)."""

    def close(self) -> None:
        """Release the pool or broker connection."""
