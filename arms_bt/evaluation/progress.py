"""Progress of an eval: a tqdm bar on a terminal, one plain line per job otherwise."""

from __future__ import annotations

import sys
import time
from typing import IO, Any

from arms_bt.outcomes import RunStatus


class Progress:
    def __init__(self, total: int, done_before: int, stream: IO[str] | None = None) -> None:
        self.stream = stream or sys.stderr
        self.total, self.done = total, 0
        self.ok = self.failed = self.errors = 0
        self.t0 = time.monotonic()
        self.bar: Any = None
        print(f"arms-bt eval: {total} job(s) to run, {done_before} already done", file=self.stream, flush=True)
        if self.stream.isatty():
            from tqdm import tqdm

            self.bar = tqdm(total=total, file=self.stream, unit="job", dynamic_ncols=True, smoothing=0.1)

    def update(self, row: dict[str, Any]) -> None:
        self.done += 1
        status = row["status"]
        self.ok += status == RunStatus.SUCCESS
        self.failed += status == RunStatus.FAILURE
        self.errors += status == RunStatus.ERROR
        counts = f"{self.ok} ok, {self.failed} failed, {self.errors} errors"
        if self.bar is not None:
            self.bar.set_postfix_str(counts, refresh=False)
            self.bar.update(1)
            return
        elapsed = time.monotonic() - self.t0
        rate = self.done / elapsed if elapsed > 0 else 0.0
        eta = (self.total - self.done) / rate if rate > 0 else float("inf")
        print(f"[{self.done}/{self.total}] {row['task']} seed {row['seed']} noise {row['noise']:g}: {status}; "
              f"{counts}; {rate:.2f} jobs/s, ETA {eta:.0f} s", file=self.stream, flush=True)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()
