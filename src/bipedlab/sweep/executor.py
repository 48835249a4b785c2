"""Submit-and-wait execution of plain top-level functions on a local pool or on Ray.

:func:`~bipedlab.sweep.runner.run_sweep` maps one function over a fixed task list;
an :class:`Executor` instead lets the caller choose each next task when a result
arrives (a gait library warm-starts a point from the neighbours solved so far).
Both backends run the same function: spawned local workers that ignore SIGINT, or
Ray tasks (``address``: ``"auto"``, ``"HOST:PORT"`` or ``"local"``).

    with Executor(Backend.LOCAL, workers=2) as ex:
        ex.submit(tag, fn, *args)
        tag, result = ex.wait_one()
"""

from __future__ import annotations

import multiprocessing
import queue
from typing import Any, Callable

from bipedlab.exceptions import ConfigError
from bipedlab.sweep.runner import Backend, _check_reachable, _ignore_sigint


class Executor:
    """A pool of workers (local processes or Ray) with ``submit`` / ``wait_one``.

    Args:
        backend: :class:`~bipedlab.sweep.runner.Backend`.
        workers: local worker processes (>= 1; also the CPUs of a ``"local"`` Ray instance).
        ray_address: ``"auto"``, ``"HOST:PORT"`` or ``"local"``.
    """

    def __init__(self, backend: Backend = Backend.LOCAL, *, workers: int = 1, ray_address: str = "auto") -> None:
        if not (isinstance(workers, int) and workers >= 1):
            raise ConfigError(f"workers must be an integer >= 1, got {workers!r}", field="workers")
        self.backend, self.workers, self.ray_address = backend, workers, ray_address
        self._pending: dict[Any, Any] = {}
        self._done: queue.Queue = queue.Queue()
        self._pool = None
        self._ray = None
        self._ray_started = False
        self._remote: dict[Callable, Any] = {}

    @property
    def in_flight(self) -> int:
        """Tasks submitted and not yet returned by :meth:`wait_one`."""
        return len(self._pending)

    @property
    def capacity(self) -> int:
        """How many tasks keep every worker busy."""
        if self._ray is not None:
            return max(1, int(self._ray.cluster_resources().get("CPU", 1)))
        return self.workers

    def __enter__(self) -> "Executor":
        if self.backend is Backend.RAY:
            self._start_ray()
        elif self.workers > 1:
            self._pool = multiprocessing.get_context("spawn").Pool(self.workers, initializer=_ignore_sigint)
        return self

    def __exit__(self, exc_type, *exc) -> None:
        if self._pool is not None:
            if exc_type is None:
                self._pool.close()
            else:
                self._pool.terminate()
            self._pool.join()
        if self._ray is not None:
            for ref in self._pending.values():
                self._ray.cancel(ref, force=True)
            if self._ray_started:
                self._ray.shutdown()

    def _start_ray(self) -> None:
        try:
            import ray
        except ImportError:
            raise ConfigError("--ray needs the 'ray' package: pip install 'ray[default]'", field="ray") from None
        self._ray = ray
        if ray.is_initialized():
            return
        kwargs: dict[str, Any] = {"include_dashboard": False, "log_to_driver": False}
        if self.ray_address == "local":
            kwargs["num_cpus"] = self.workers
        else:
            _check_reachable(self.ray_address)
            kwargs["address"] = self.ray_address
        try:
            ray.init(**kwargs)
        except (ConnectionError, RuntimeError, ValueError) as exc:
            raise ConfigError(f"--ray {self.ray_address}: cannot connect to a Ray cluster ({exc})", field="ray") from None
        self._ray_started = True

    def submit(self, tag: Any, fn: Callable, *args: Any) -> None:
        """Start ``fn(*args)``; its result comes back from :meth:`wait_one` with ``tag``."""
        if self._ray is not None:
            if fn not in self._remote:
                self._remote[fn] = self._ray.remote(fn)
            self._pending[tag] = self._remote[fn].remote(*args)
        elif self._pool is not None:
            self._pending[tag] = self._pool.apply_async(fn, args, callback=lambda r, t=tag: self._done.put((t, r, None)),
                                                        error_callback=lambda e, t=tag: self._done.put((t, None, e)))
        else:  # one worker: run now, in this process (its caches stay warm)
            self._pending[tag] = None
            try:
                self._done.put((tag, fn(*args), None))
            except Exception as exc:  # re-raised by wait_one, as a worker's error would be
                self._done.put((tag, None, exc))

    def wait_one(self) -> tuple[Any, Any]:
        """The (tag, result) of the next finished task; a task's exception is raised here."""
        if not self._pending:
            raise RuntimeError("wait_one: nothing submitted")
        if self._ray is not None:
            by_ref = {ref: tag for tag, ref in self._pending.items()}
            done, _ = self._ray.wait(list(by_ref), num_returns=1)
            tag = by_ref[done[0]]
            del self._pending[tag]
            return tag, self._ray.get(done[0])
        while True:
            try:
                tag, result, err = self._done.get(timeout=0.2)  # a timeout keeps Ctrl-C responsive
                break
            except queue.Empty:
                continue
        del self._pending[tag]
        if err is not None:
            raise err
        return tag, result
