"""The arguments of ``arms-bt eval`` (kept apart so that building the CLI's parser imports nothing heavy)."""

from __future__ import annotations

from pathlib import Path
from typing import Any

DEFAULT_TIMEOUT = 300.0  # [s] wall-clock guard per job


def add_parser(sub: Any) -> None:
    e = sub.add_parser(
        "eval", help="run a task over many seeds and noise levels and summarise how often it succeeds",
        description="Run each (task, seed, noise) as `arms-bt run` would, on long-lived workers, appending one row per "
                    "job to DIR/results.jsonl; then write DIR/results.parquet, DIR/summary.md (success rates with 95% "
                    "Wilson intervals, times, top failure reasons) and plots. The same command again runs only the "
                    "jobs that have no row yet. Exit status: 0 every job ran (whatever its outcome); 2 bad input; "
                    "3 internal error; 130 interrupted (the rows written so far are kept).")
    e.add_argument("files", nargs="+", type=Path, metavar="FILE")
    e.add_argument("--task", help="the task to run in each file (default: every task of each file)")
    e.add_argument("--seeds", required=True, help="seeds: N, A-B (inclusive) or a comma list of those, e.g. 0-999")
    e.add_argument("--noise", default="0", metavar="METRES[,METRES...]", help="estimator noise levels per axis [m] (default 0)")
    e.add_argument("--out", type=Path, required=True, metavar="DIR", help="folder for the results (created if missing)")
    e.add_argument("--workers", type=int, help="worker processes (default: the machine's cores; with ray: the cluster's CPUs)")
    e.add_argument("--backend", choices=("local", "ray"), default="local", help="local processes (default) or Ray")
    e.add_argument("--ray-address", metavar="ADDRESS", help="a running Ray cluster (auto, or ray://HOST:10001); default: a local Ray")
    e.add_argument("--perturb", action="append", default=[], metavar="KIND:ARGS@WHEN",
                   help="a perturbation of every job, as for `arms-bt run --perturb` (repeatable)")
    e.add_argument("--monitor", choices=("on", "off"), default="on", help="as for `arms-bt run` (default on)")
    e.add_argument("--recovery", choices=("on", "off"), default="on", help="as for `arms-bt run` (default on)")
    e.add_argument("--timeout", type=float, default=DEFAULT_TIMEOUT, metavar="SECONDS",
                   help=f"wall-clock guard per job; past it the job is an error and its worker is replaced (default {DEFAULT_TIMEOUT:g})")
