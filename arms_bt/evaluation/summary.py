"""The summary of an eval: per task and noise, the success rate with its 95% Wilson interval, times, reasons."""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np

from arms_bt.outcomes import RunStatus

Z95 = 1.959963984540054  # the standard normal's 97.5% quantile
TOP_REASONS = 5


def wilson(successes: int, n: int, z: float = Z95) -> tuple[float, float]:
    """The Wilson score interval of a binomial proportion; (0, 1) for n = 0."""
    if n == 0:
        return 0.0, 1.0
    p = successes / n
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    low, high = max(0.0, centre - half), min(1.0, centre + half)
    return (0.0 if successes == 0 else min(low, p)), (1.0 if successes == n else max(high, p))  # exact at the ends


def failure_label(row: dict[str, Any]) -> str:
    """What a not-successful job is counted under: the failing node and its reason."""
    if row["status"] == RunStatus.ERROR:
        return f"error: {row.get('error') or row.get('failure_reason')}"
    return f"{row.get('failure_node')}: {row.get('failure_reason')}"


@dataclass(frozen=True)
class Group:
    file: str
    task: str
    noise: float
    n: int
    successes: int
    errors: int
    low: float  # 95% Wilson interval of the success rate
    high: float
    verify: tuple[float, float] | None  # median, p95 [s]
    execute: tuple[float, float] | None
    reasons: tuple[tuple[str, int, int], ...]  # (label, count, one seed to re-run), most frequent first

    @property
    def rate(self) -> float:
        return self.successes / self.n if self.n else 0.0


def _quantiles(values: list[float]) -> tuple[float, float] | None:
    return (float(np.median(values)), float(np.percentile(values, 95))) if values else None


def groups(rows: Iterable[dict[str, Any]]) -> list[Group]:
    by: dict[tuple[str, str, float], list[dict[str, Any]]] = {}
    for r in rows:
        by.setdefault((r["file"], r["task"], r["noise"]), []).append(r)
    out = []
    for (file, task, noise), rs in sorted(by.items()):
        ok = sum(r["status"] == RunStatus.SUCCESS for r in rs)
        counts: Counter[str] = Counter()
        seed_of: dict[str, int] = {}
        for r in sorted(rs, key=lambda r: r["seed"]):
            if r["status"] != RunStatus.SUCCESS:
                label = failure_label(r)
                counts[label] += 1
                seed_of.setdefault(label, r["seed"])
        out.append(Group(
            file, task, noise, len(rs), ok, sum(r["status"] == RunStatus.ERROR for r in rs), *wilson(ok, len(rs)),
            _quantiles([r["verify_time"] for r in rs if r.get("verify_time") is not None]),
            _quantiles([r["execute_time"] for r in rs if r.get("execute_time") is not None]),
            tuple((label, c, seed_of[label]) for label, c in counts.most_common(TOP_REASONS)),
        ))
    return out


def _times(q: tuple[float, float] | None) -> str:
    return f"{q[0]:.2f} / {q[1]:.2f}" if q else "-"


def markdown(gs: Sequence[Group], header: str) -> str:
    """summary.md: a table per task and noise, then the top failure reasons, each with a seed to re-run."""
    lines = [f"# {header}", "", "| file | task | noise [m] | jobs | successes | rate | 95% Wilson | errors | verify s median / p95 "
             "| execute s median / p95 |", "|---|---|---|---|---|---|---|---|---|---|"]
    for g in gs:
        lines.append(f"| {g.file} | {g.task} | {g.noise:g} | {g.n} | {g.successes} | {g.rate:.1%} | {g.low:.1%} – {g.high:.1%} "
                     f"| {g.errors} | {_times(g.verify)} | {_times(g.execute)} |")
    for g in gs:
        if g.reasons:
            lines += ["", f"## {g.file}: {g.task}, noise {g.noise:g}: top failure reasons", ""]
            for label, count, seed in g.reasons:
                again = f"arms-bt run {g.file} --task {g.task} --seed {seed} --noise {g.noise:g}"
                lines.append(f"- {count} × {label} (e.g. seed {seed}: `{again}`)")
    return "\n".join(lines) + "\n"
