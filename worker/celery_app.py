"""Celery wiring: the same task functions behind Redis, and the Celery dispatcher.

Start a worker with ``tsb worker`` (or ``celery -A worker.celery_app worker``).
"""

from __future__ import annotations

from celery import Celery, signals

from app.config import Settings, load_settings
from app.db import Database

from . import runtime, tasks
from .breaker import CircuitBreaker
from .liveness import ChildBeater
from .reaper import Reaper, RedisLock


def make_celery(settings: Settings) -> Celery:
    """A Celery app: late acks, one message prefetched, visibility timeout above the chunk time limits."""
    app = Celery("tsb", broker=settings.broker_url)
    app.conf.update(
        task_acks_late=True,
        task_reject_on_worker_lost=True,
        worker_prefetch_multiplier=1,
        task_ignore_result=True,
        task_default_queue=settings.queue,
        task_soft_time_limit=settings.chunk_soft_time_limit_s,
        task_time_limit=settings.chunk_hard_time_limit_s,
        broker_transport_options={"visibility_timeout": settings.visibility_timeout_s,
                                  "socket_connect_timeout": BROKER_CONNECT_TIMEOUT_S},
        broker_connection_timeout=BROKER_CONNECT_TIMEOUT_S,
        broker_connection_retry_on_startup=True,
        worker_hijack_root_logger=False,
        worker_send_task_events=False,
    )
    dispatcher = CeleryDispatcher(app, settings.queue, patient=True)  # follow-ups wait out a broker restart
    for name in tasks.TASKS:
        def run(*ids: str, _name: str = name) -> None:
            for follow in tasks.execute(_name, ids):
                dispatcher.submit(*follow)
        app.task(name=name)(run)
    return app


# a send from a worker (a follow-up task) waits out a broker restart: about 30 s of retries
PATIENT_RETRY = {"max_retries": 20, "interval_start": 0.2, "interval_step": 0.5, "interval_max": 2.0}
# a send from the API holds a client: about 1 s of retries, then 503 (a job is recorded failed, see routes/jobs)
API_RETRY = {"max_retries": 2, "interval_start": 0.2, "interval_step": 0.5, "interval_max": 0.7}
BROKER_CONNECT_TIMEOUT_S = 2.0
BREAKER_OPEN_S = 5.0


class CeleryDispatcher:
    """Dispatcher that sends tasks by name to the Redis broker (ids only in the message).

    ``patient=False`` (the API): a short retry policy and a circuit breaker, so a submission while the
    broker is down fails within ~2 s and later ones at once until the breaker half-opens (5 s).
    """

    def __init__(self, app: Celery, queue: str, patient: bool = False):
        self.app, self.queue, self.patient = app, queue, patient
        self.breaker = CircuitBreaker(BREAKER_OPEN_S)

    @classmethod
    def from_settings(cls, settings: Settings) -> "CeleryDispatcher":
        return cls(make_celery(settings), settings.queue)

    def submit(self, task_name: str, *ids: str) -> None:
        if task_name not in tasks.TASKS:
            raise KeyError(f"unknown task {task_name!r}")
        def send() -> None:
            self.app.send_task(task_name, args=list(ids), queue=self.queue, retry=True,
                               retry_policy=PATIENT_RETRY if self.patient else API_RETRY)

        if self.patient:
            send()
        else:
            self.breaker.call(send)

    def ping(self) -> bool:
        try:
            with self.app.connection_for_write() as conn:
                conn.ensure_connection(max_retries=1, timeout=2)
            return True
        except Exception:  # noqa: BLE001 - any broker failure means "not ready"
            return False

    def close(self) -> None:
        self.app.close()


@signals.worker_process_init.connect
def _init_process(**_: object) -> None:
    runtime.init_process(load_settings().database_url)


_reaper: list[tuple[Reaper, RedisLock]] = []
_beater: list[ChildBeater] = []


@signals.worker_ready.connect
def _start_reaper(sender: object = None, **_: object) -> None:
    """Every worker's main process beats for its pool's chunks and runs a reaper (one sweeps at a time)."""
    cfg = load_settings()
    if cfg.chunk_heartbeat_s > 0:
        _beater.append(ChildBeater(Database(cfg.database_url, cfg.db_retry_s), cfg.chunk_heartbeat_s).start())
    if cfg.reaper_interval_s <= 0:
        return
    lock = RedisLock(cfg.broker_url, f"tsb:reaper:{cfg.queue}", ttl_s=3 * cfg.reaper_interval_s)
    reaper = Reaper(Database(cfg.database_url, cfg.db_retry_s), CeleryDispatcher(celery_app, cfg.queue, patient=True),
                    cfg.reaper_interval_s, cfg.chunk_lease_s, cfg.chunk_max_attempts,
                    max(cfg.chunk_lease_s, cfg.chunk_hard_time_limit_s), turn=lock).start()
    _reaper.append((reaper, lock))


@signals.worker_shutdown.connect
def _stop_reaper(**_: object) -> None:
    while _beater:
        beater = _beater.pop()
        beater.stop()
        beater.db.dispose()
    while _reaper:
        reaper, lock = _reaper.pop()
        reaper.stop()
        lock.release()
        reaper.db.dispose()


celery_app = make_celery(load_settings())
app = celery_app
