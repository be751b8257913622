"""Reaching a Dask cluster: a running scheduler by address, or a local cluster started (and
stopped) for one command."""

from __future__ import annotations

import contextlib
import logging
import os
import socket
from typing import Any, Iterator

from shadertoy_cli.errors import ClusterError
from shadertoy_cli.farm import require_dask

#: Seconds to wait for a scheduler that accepts the connection to answer.
CONNECT_TIMEOUT = 10.0
#: Dask's default scheduler port, for an address given without one.
DEFAULT_PORT = 8786
#: Where a local cluster's servers listen: this machine only, on a port the system picks.
LOOPBACK_ANY_PORT = "127.0.0.1:0"


def check_reachable(address: str, timeout: float = 5.0) -> None:
    """Fail at once, in one line, when nothing listens at a tcp:// or tls:// ``address`` (Dask's
    own client would retry until its timeout and then say only that it timed out)."""
    from distributed.comm import parse_address, parse_host_port

    try:
        scheme, location = parse_address(address)
        if scheme not in ("tcp", "tls"):
            return
        host, port = parse_host_port(location, DEFAULT_PORT)
    except ValueError as e:
        raise ClusterError(f"--cluster {address!r} is not a scheduler address like "
                           f"tcp://HOST:{DEFAULT_PORT} ({e})") from None
    try:
        socket.create_connection((host, port), timeout).close()
    except OSError as e:
        raise ClusterError(f"cannot reach a Dask scheduler at {address}: "
                           f"{e.strerror or e or type(e).__name__}; start one with `dask "
                           "scheduler` and workers with `dask worker` (docs/scaling.md), or "
                           "use --workers N for a local cluster") from None


def local_env(workers: int) -> dict[str, str]:
    """The environment of a local cluster's workers: llvmpipe's rasterizer threads shared out
    between them (unless ``LP_NUM_THREADS`` is set), so N workers do not each start a thread per
    core."""
    if "LP_NUM_THREADS" in os.environ:
        return {}
    return {"LP_NUM_THREADS": str(max(1, (os.cpu_count() or 1) // workers))}


def direct_to_workers() -> bool:
    """Whether the client fetches frames from the workers themselves: yes, unless Dask's config
    (``distributed.client.direct-to-workers``) says otherwise. Through the scheduler (Dask's own
    default) every frame would cross the network twice and the scheduler would relay them all;
    a client that cannot reach the workers sets ``DASK_DISTRIBUTED__CLIENT__DIRECT_TO_WORKERS=False``."""
    import dask

    configured = dask.config.get("distributed.client.direct-to-workers", None)
    return True if configured is None else bool(configured)


#: Dask's diagnostics for its dashboard, and what one worker has no use for, off in the
#: in-process cluster (which has neither a dashboard nor other workers): the worker's
#: statistical profiler (a sample of the task thread's stack every 10 ms), the scheduler's and
#: worker's system monitors (psutil every 0.5 s), the event loop's health check (every 20 ms;
#: it only logs, and the logs are silenced), work stealing (every second, with nowhere to
#: steal to) and the memory monitor's pace (every 100 ms; it still pauses and spills, once a
#: second). On the event loop this process shares, they cost 0.53-0.76 s of CPU in a
#: 120-frame render; the first two off, 0.15-0.18 s; all of them, 0.06-0.07 s (CPU time of
#: the event loop's thread, read from /proc).
QUIET = {"distributed.worker.profile.enabled": False,
         "distributed.admin.system-monitor.interval": "1h",
         "distributed.admin.tick.interval": "1s",
         "distributed.scheduler.work-stealing": False,
         "distributed.worker.memory.monitor-interval": "1s"}


def in_process(workers: int | None) -> bool:
    """Whether ``--workers N`` runs its Dask worker in this process: for one worker, yes.

    A local cluster of worker *processes* costs 2.4-3.6 s of wall time to start and stop on the
    project's 2-core machine (a nanny and a worker process, each importing Dask; ~2 s of CPU),
    which alone is a third of a 120-frame render; in this process it costs ~0.05 s
    (docs/scaling.md, "Overhead"). Nothing is lost: GL runs in a GL worker process either way
    (the render API's, kept for every task), and a crash of the Dask worker could only be a
    crash of the client. Several workers stay processes: in one process they would share that
    one GL worker, one task at a time."""
    return workers is not None and workers <= 1


@contextlib.contextmanager
def open_client(address: str | None = None, workers: int | None = None) -> Iterator[Any]:
    """A Dask client for ``address``, or for a local cluster of ``workers`` (one thread each)
    that is closed with it: one worker runs in this process (:func:`in_process`, talking over
    Dask's in-process transport), several run as processes; a local cluster listens on
    127.0.0.1 only."""
    distributed = require_dask("--workers" if address is None else "--cluster")
    if address is not None:
        check_reachable(address)
        try:
            client = distributed.Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False,
                                        direct_to_workers=direct_to_workers())
        except (OSError, TimeoutError) as e:
            raise ClusterError(f"cannot connect to the Dask scheduler at {address}: "
                               f"{e}") from None
        with contextlib.closing(client):
            yield client
        return
    n = workers or 1
    if in_process(n):
        with _in_process_cluster(distributed) as client:
            yield client
        return
    before = _children()
    cluster = distributed.LocalCluster(
        n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
        dashboard_address=LOOPBACK_ANY_PORT, silence_logs=logging.CRITICAL, env=local_env(n))
    try:
        with distributed.Client(cluster, set_as_default=False,
                                direct_to_workers=direct_to_workers()) as client:
            yield client
    finally:
        cluster.close()
        _end_stragglers(before)


@contextlib.contextmanager
def _in_process_cluster(distributed: Any) -> Iterator[Any]:
    """A scheduler and one one-thread worker in this process, on Dask's in-process transport,
    without a dashboard, nor the diagnostics only a dashboard shows (:data:`QUIET`).

    The scheduler and the worker each start an HTTP server all the same (Dask's health and
    metrics routes), which, on the in-process transport, would listen on every interface, the
    scheduler's at port 8787 (or, with a warning on stderr, elsewhere when something has it,
    as a notebook's Dask dashboard does): both listen on 127.0.0.1, on a port the system
    picks."""
    import dask

    from shadertoy_cli.render import worker as gl_workers

    # The GL worker first, forked before Dask starts its threads (as the CLI does it), and
    # forked again after a failed render ended it: the in-process worker's tasks leave
    # moderngl unimported here (farm/tasks.py), since spawning would re-run a calling script
    # that lacks an `if __name__ == "__main__":` guard.
    gl_workers.warm_up()
    with dask.config.set(QUIET):  # read when the scheduler and worker are made
        cluster = distributed.LocalCluster(
            n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None,
            scheduler_kwargs={"dashboard_address": LOOPBACK_ANY_PORT},
            worker_dashboard_address=LOOPBACK_ANY_PORT, silence_logs=logging.CRITICAL)
    try:
        with distributed.Client(cluster, set_as_default=False) as client:
            yield client
    except BaseException:
        # stopped early (an error, Ctrl-C, SIGTERM): a task may still be drawing on the
        # worker's thread, and closing the worker waits for it. Ending the GL worker ends that
        # task now (its next receive fails); the next render starts a fresh one.
        gl_workers.drop_shared()
        raise
    finally:
        cluster.close()


def _children() -> set[int]:
    import psutil  # a dependency of distributed

    return {p.pid for p in psutil.Process().children(recursive=True)}


def _end_stragglers(before: set[int], grace: float = 5.0) -> None:
    """End the worker processes a closed local cluster left behind (a nanny's worker can outlive
    ``close()`` on a loaded machine): nothing we started may be left running. Processes that
    live as long as this one (multiprocessing's resource tracker and fork server) stay."""
    import psutil

    left = []
    for p in psutil.Process().children(recursive=True):
        try:
            if p.pid in before:
                continue
            cmd = " ".join(p.cmdline())
        except psutil.Error:
            continue
        if "resource_tracker" not in cmd and "forkserver" not in cmd:
            left.append(p)
    for p in left:
        with contextlib.suppress(psutil.Error):
            p.terminate()
    _, alive = psutil.wait_procs(left, timeout=grace)
    for p in alive:
        with contextlib.suppress(psutil.Error):
            p.kill()
