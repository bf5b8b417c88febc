"""Long work run by the server as jobs: a thread pool, progress and cancel, results as runs.

A job is a row of the store (``queued`` -> ``running`` -> ``done`` | ``failed`` |
``cancelled``); the work runs in a pool of worker threads of the server process (the models
are vectorised numpy, which releases the GIL in its loops). Progress is written to the row as
the work reports it (at most every 0.2 s); ``DELETE /api/jobs/{id}`` sets a flag the work's
progress callback checks, so a sweep stops after its current chunk and an uncertainty run
after its current sample. The result is saved as a run with the job's exact inputs and the
terramech version. A job the server was running when it stopped is marked ``interrupted``
when the server starts again (:meth:`terramech.store.Store.interrupt_active_jobs`).
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import threading
import time
from collections.abc import Callable
from typing import Any

from terramech import __version__
from terramech.errors import TerramechError
from terramech.store import Store

__all__ = ["Cancelled", "JobRunner"]

log = logging.getLogger("terramech.web")


class Cancelled(Exception):
    """Raised inside a job's progress callback once the job is cancelled."""


#: work(inputs, progress) -> JSON-safe result; progress(done, total) raises Cancelled
Work = Callable[[dict[str, Any], Callable[[int, int], None]], Any]


class JobRunner:
    """Runs jobs in ``workers`` threads and keeps their rows up to date."""

    def __init__(self, store: Store, workers: int = 1) -> None:
        self.store = store
        self.pool = cf.ThreadPoolExecutor(max_workers=workers, thread_name_prefix="terramech-job")
        self._cancel: dict[str, threading.Event] = {}
        self._lock = threading.Lock()

    def submit(
        self, kind: str, inputs: dict[str, Any], client: str, work: Work, name: str | None = None
    ) -> str:
        """Record a queued job and start it; returns its id. ``name``: the name of the run
        it saves (default: made from its kind and inputs)."""
        jid = self.store.add_job(kind, inputs, client)
        with self._lock:
            self._cancel[jid] = threading.Event()
        self.pool.submit(self._run, jid, kind, inputs, work, name)
        return jid

    def cancel(self, jid: str) -> bool:
        """Ask a queued or running job to stop; True if it was active."""
        with self._lock:
            flag = self._cancel.get(jid)
        if flag is not None:
            flag.set()
        return self.store.update_job(
            jid, only_active=True, status="cancelled", error="cancelled by the user"
        )

    def _run(
        self, jid: str, kind: str, inputs: dict[str, Any], work: Work, name: str | None = None
    ) -> None:
        with self._lock:
            flag = self._cancel[jid]
        try:
            if flag.is_set() or not self.store.update_job(jid, only_active=True, status="running"):
                return
            last = [0.0]

            def progress(done: int, total: int) -> None:
                if flag.is_set():
                    raise Cancelled
                now = time.monotonic()
                if now - last[0] >= 0.2 or done >= total:
                    last[0] = now
                    frac = 0.0 if total <= 0 else min(1.0, done / total)
                    self.store.update_job(
                        jid, only_active=True, done=int(done), total=int(total), progress=frac
                    )

            result = work(inputs, progress)
            if flag.is_set():
                return
            run_id = self.store.add_run(
                kind, inputs, result, version=__version__, job_id=jid, name=name
            )
            self.store.update_job(jid, only_active=True, status="done", progress=1.0, run_id=run_id)
        except Cancelled:
            pass  # the row already says cancelled
        except TerramechError as exc:
            self.store.update_job(jid, only_active=True, status="failed", error=str(exc))
        except Exception:
            log.exception("job %s (%s) failed", jid, kind)
            self.store.update_job(
                jid,
                only_active=True,
                status="failed",
                error="internal error (logged by the server)",
            )
        finally:
            with self._lock:
                self._cancel.pop(jid, None)

    def shutdown(self) -> None:
        """Cancel every job and wait for the workers (on server shutdown)."""
        with self._lock:
            flags = list(self._cancel.values())
        for flag in flags:
            flag.set()
        self.pool.shutdown(wait=True, cancel_futures=True)
        self.store.interrupt_active_jobs()
