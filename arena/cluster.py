"""A study's runs as tasks on a Dask distributed cluster (``delp arena study --scheduler tcp://HOST:PORT``).

Imported only for ``--scheduler`` (it imports ``distributed``, the ``delp[dask]`` extra).  Each run is one
task, keyed by the study's parameters and the run's (boxes, policy, seed, level), submitted in the order
of the runs (earlier runs at a higher priority); the rules files travel with the tasks, so a worker on
another machine needs delp installed (the same version), not the files.  Results are collected as they
finish, by key (`study._Collector`): a task Dask runs again because its worker died counts once, and the
study's order does not depend on which worker finished first.  A task whose workers keep dying
(Dask's ``distributed.scheduler.allowed-failures``, 3 by default) ends the study with an error.
"""

from __future__ import annotations

import hashlib
from typing import Callable

import distributed  # type: ignore[import-not-found, unused-ignore]  # the delp[dask] extra

from .errors import ArenaError


class ClusterError(ArenaError):
    """The cluster could not run the study (unreachable scheduler, workers that keep dying, no delp on a
    worker).  Exit code 1: not a usage error."""

    exit_code = 1


def connect(address: str, timeout: float = 15.0) -> distributed.Client:
    try:
        return distributed.Client(address, timeout=timeout, set_as_default=False)
    except ValueError as e:  # an address dask cannot parse (an unknown protocol)
        raise ArenaError(f"not a scheduler address: {address!r} ({e}); expected tcp://HOST:PORT",
                         "--scheduler") from None
    except (OSError, TimeoutError) as e:
        raise ClusterError(f"cannot reach the Dask scheduler at {address}: {e}", "--scheduler") from None


def run_on_cluster(address: str, todo: list[tuple[tuple, tuple]], rules: dict[str, str] | None,
                   add: Callable[[tuple, object], None], *, prefix: str, timeout: float = 15.0) -> None:
    """Run every ``(key, args)`` of ``todo`` as a task of the cluster at ``address``; ``add(key, summary)``
    as each finishes (in the calling thread).  On any exception (Ctrl-C included) the tasks left are
    cancelled before it propagates."""
    from .study import _run_shipped

    client = connect(address, timeout)
    futures: list[distributed.Future] = []
    try:
        keys = {}
        for i, (key, args) in enumerate(todo):
            boxes, policy, seed, level = key
            tkey = f"{prefix}-b{boxes}-p{hashlib.sha256(policy.encode()).hexdigest()[:8]}-s{seed}-l{level}"
            fut = client.submit(_run_shipped, args, rules, key=tkey, pure=False, priority=-i)
            keys[fut.key] = key
            futures.append(fut)
        for fut in distributed.as_completed(futures, loop=client.loop):
            try:
                summary = fut.result()
            except distributed.KilledWorker as e:
                raise ClusterError(f"the run of seed {keys[fut.key][2]} at level {keys[fut.key][3]} "
                                   f"({keys[fut.key][0]} boxes) lost every worker that ran it ({e}); "
                                   "the workers may be short of memory", "--scheduler") from None
            except ImportError as e:  # a worker without delp (or another version of it)
                raise ClusterError(f"a worker cannot run delp's tasks: {e}; install the same delp on every "
                                   "worker (pip install 'delp[dask]')", "--scheduler") from None
            add(keys[fut.key], summary)
    except BaseException:
        if futures:
            try:
                client.cancel(futures, force=True)
            except Exception:  # pragma: no cover - the scheduler went away: nothing left to cancel
                pass
        raise
    finally:
        try:
            client.close()
        except Exception:  # pragma: no cover
            pass

