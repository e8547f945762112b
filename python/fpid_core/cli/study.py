"""`fpid study STUDY.toml`: a campaign of tunings and Monte Carlo evaluations on Dask (fpid_core.study)."""

from __future__ import annotations

import argparse
import logging
import os
import signal
import sys
from typing import Any

from ._common import EXIT_INTERRUPTED, EXIT_OK, CommandError


#: How many local worker processes per core ``--workers`` may start.
MAX_WORKERS_PER_CORE = 4


def add_parser(sub: Any) -> None:
    p = sub.add_parser("study", help="run a study (paths x controllers x optimizers x seeds, Monte Carlo) on Dask")
    p.add_argument("spec", help="the study's TOML file (docs/study.md)")
    p.add_argument("--out", default=None, help="results folder (default: ./<study name>)")
    p.add_argument("--scheduler", default=None, metavar="ADDRESS",
                   help="an existing Dask scheduler, e.g. tcp://host:8786 (default: a local cluster)")
    p.add_argument("--workers", type=int, default=None,
                   help="worker processes of the local cluster (default: the cores; 0: run in this process)")
    p.add_argument("--resume", action="store_true", help="continue the study in --out, skipping finished tasks")
    p.set_defaults(func=run)


def _client(args: argparse.Namespace) -> tuple[Any, Any]:
    try:
        from distributed import Client, LocalCluster
    except ImportError as e:
        raise CommandError(f"fpid study needs dask[distributed]: `pip install fpid[study]` ({e})") from None
    if args.scheduler is not None:
        scheme = args.scheduler.split("://", 1)[0] if "://" in args.scheduler else "tcp"
        if scheme != "tcp":
            # Dask knows more schemes, but tls:// needs certificates and ucx:// a UCX install, which this command
            # does not configure: its errors were Dask's internals (an abstract class, a missing ssl_context).
            raise CommandError(f"--scheduler {args.scheduler!r}: fpid study connects over tcp:// only "
                               f"(not {scheme}://); give tcp://HOST:PORT")
        try:
            client = Client(args.scheduler, timeout="10s")
        except (OSError, TimeoutError, TypeError, ValueError) as e:
            raise CommandError(f"--scheduler {args.scheduler!r}: cannot reach it ({e})") from None
        return client, None
    workers = args.workers if args.workers is not None else (os.cpu_count() or 1)
    # One thread per worker process: each task's rollouts run in C++, so processes are the parallelism. The
    # workers start with Ctrl-C ignored (a disposition a child inherits): a terminal's Ctrl-C reaches the whole
    # process group, and this process, not each worker, should answer it, by closing the cluster.
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0")
    finally:
        signal.signal(signal.SIGINT, previous)
    return Client(cluster), cluster


def _silence() -> None:
    # Every logger of the process: Dask configures its own with explicit levels (distributed.client among them),
    # which a level on "distributed" would not reach. The process is shutting down; nothing else logs.
    logging.disable(logging.CRITICAL)


def _interrupt(signum: int, frame: Any) -> None:
    _silence()
    raise KeyboardInterrupt


def _quiet_shutdown(client: Any) -> None:
    """After Ctrl-C: the complaints of the scheduler, the client and the workers about the work cancelled are not
    the user's news; the workers of a local cluster are told too (a remote cluster's logs are its own)."""
    _silence()
    if client is not None:
        try:
            client.run(_silence, wait=True)
        except Exception:  # a worker already gone: nothing of its left to say
            pass


def run(args: argparse.Namespace) -> int:
    """Run the study; print where its rows are."""
    from tqdm import tqdm

    from .. import study
    from .._io import FolderInUse

    spec = study.load(args.spec)  # refused before any worker starts
    if args.workers is not None and args.workers < 0:
        raise CommandError(f"--workers must be >= 0, got {args.workers}")
    cores = os.cpu_count() or 1
    # Each local worker is a process running one task at a time in C++: beyond a few per core they only compete
    # for memory (100000 were accepted, and forked until the machine gave out). More machines: --scheduler.
    if args.workers is not None and args.workers > MAX_WORKERS_PER_CORE * cores:
        raise CommandError(f"--workers {args.workers} is more than {MAX_WORKERS_PER_CORE} per core of this machine "
                           f"({cores} cores: at most {MAX_WORKERS_PER_CORE * cores}); for more workers, start a Dask "
                           "cluster and pass --scheduler")
    out = args.out if args.out is not None else spec.name
    client = cluster = None
    if args.scheduler is not None or args.workers != 0:
        client, cluster = _client(args)
        print(f"Dask dashboard: {client.dashboard_link}")
    bar = tqdm(total=None, unit="task", desc=spec.name, leave=True)

    def progress(done: int, total: int, key: str) -> None:
        bar.total = total
        bar.n = done
        bar.refresh()

    # Silenced the moment Ctrl-C arrives, before the KeyboardInterrupt unwinds: the client's event-loop thread
    # starts complaining about the cancelled calls at once (a race the test lost now and then).
    previous = signal.getsignal(signal.SIGINT)
    if cluster is not None and previous is signal.default_int_handler:
        signal.signal(signal.SIGINT, _interrupt)
    try:
        summary = study.run(spec, out, client=client, resume=args.resume, progress=progress)
    except KeyboardInterrupt:
        _quiet_shutdown(client if cluster is not None else None)
        print(f"interrupted: finished tasks are kept in {out}; continue with --resume")
        return EXIT_INTERRUPTED
    except FolderInUse as e:
        raise CommandError(str(e)) from None
    finally:
        if signal.getsignal(signal.SIGINT) is _interrupt:
            signal.signal(signal.SIGINT, previous)
        bar.close()
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()
        logging.disable(logging.NOTSET)  # closed: a caller in the same process (a test) logs again
    for note in summary["damaged"]:
        print(f"fpid study: {note}", file=sys.stderr)
    print(f"{summary['ran']} task(s) run, {summary['skipped']} already done, {summary['failed_rows']} failed row(s); "
          f"rows in {os.path.join(out, 'rows')} (pandas.read_parquet reads the folder), "
          f"{summary['elapsed_s']:.1f} s")
    return EXIT_OK
