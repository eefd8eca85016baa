"""``--workers``, ``--scheduler``, ``--checkpoint`` and ``--block-size``: where and how blocks run."""

from __future__ import annotations

import argparse
import contextlib
import logging
from collections.abc import Iterator
from pathlib import Path
from typing import Any

from .base import InputError
from .output import check_writable_file

__all__ = ["cluster_arguments", "dask_client", "run_options"]

INSTALL = 'pip install "isoscale[distributed]"'


def cluster_arguments(parser: argparse.ArgumentParser) -> None:
    where = parser.add_mutually_exclusive_group()
    where.add_argument(
        "--workers", type=int, metavar="N", help=f"cull on a local Dask cluster of N processes ({INSTALL})"
    )
    where.add_argument(
        "--scheduler", metavar="ADDRESS", help="cull on an existing Dask cluster (e.g. tcp://10.0.0.1:8786)"
    )
    parser.add_argument(
        "--checkpoint",
        type=Path,
        metavar="FILE",
        help="record finished blocks in FILE (JSON, rewritten atomically every 2 s); "
        "run again with the same FILE to resume",
    )
    parser.add_argument("--block-size", type=int, metavar="N", help="designs per block (default 1,048,576)")


def run_options(args: argparse.Namespace) -> dict[str, Any]:
    """``checkpoint`` and ``block_size`` for the runner, checked before any work."""
    if args.workers is not None and args.workers < 1:
        raise ValueError(f"--workers must be at least 1, got {args.workers}")
    if args.block_size is not None and args.block_size < 1:
        raise ValueError(f"--block-size must be at least 1 design, got {args.block_size}")
    options: dict[str, Any] = {"block_size": args.block_size}
    if args.checkpoint is not None:
        options["checkpoint"] = check_writable_file(args.checkpoint, "--checkpoint")
    return {k: v for k, v in options.items() if v is not None}


@contextlib.contextmanager
def dask_client(args: argparse.Namespace) -> Iterator[Any]:
    """A Dask client for ``--workers`` (a local cluster, closed at the end) or ``--scheduler``; else None."""
    if args.workers is None and args.scheduler is None:
        yield None
        return
    option = "--workers" if args.workers is not None else "--scheduler"
    try:
        from distributed import Client
    except ImportError:
        raise InputError(f"{option} needs Dask, which is not installed: {INSTALL}") from None
    if args.workers is not None:
        from ..optimizers.blocks import local_cluster

        with local_cluster(args.workers, silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
            yield client
        return
    try:
        client = Client(args.scheduler, timeout="10s")
    except (OSError, TimeoutError, ValueError) as error:
        raise InputError(f"--scheduler {args.scheduler}: cannot connect ({error})") from None
    # A lost scheduler ends the run with one clear error (exit 4), not the client's tracebacks.
    loggers = [logging.getLogger(name) for name in ("distributed", "distributed.client")]
    levels = [logger.level for logger in loggers]
    for logger in loggers:
        logger.setLevel(logging.CRITICAL)
    try:
        with client:
            yield client
    finally:
        for logger, level in zip(loggers, levels, strict=True):
            logger.setLevel(level)
