"""Results that are never lost: one JSON line per job, flushed and fsynced as it comes; Parquet at the end.

Reading tolerates a torn last line (a kill during a write): it is dropped
and cut off the file, so that the next row starts on a line of its own.
A key seen twice (two evals writing to one folder) keeps its first row.
"""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

from arms_bt.errors import InputError

RESULTS = "results.jsonl"
PARQUET = "results.parquet"
_NESTED = ("routes", "behaviours", "failure_counts", "final_check")  # JSON text in the Parquet copy


def ensure_folder(folder: Path) -> None:
    """The results folder, created if missing; InputError when it is a file or cannot be created."""
    if folder.exists() and not folder.is_dir():
        raise InputError(f"--out {folder}: not a folder")
    try:
        folder.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise InputError(f"--out {folder}: cannot create it: {exc.strerror}") from None


class ResultStore:
    def __init__(self, folder: Path) -> None:
        ensure_folder(folder)
        self.folder = folder
        self.path = folder / RESULTS
        self.rows: dict[str, dict[str, Any]] = {}
        self._load()
        self._file = self.path.open("a", encoding="utf-8")

    def _load(self) -> None:
        if not self.path.exists():
            return
        data = self.path.read_bytes()
        good = 0  # bytes up to the end of the last complete, parsable line
        for line in data.splitlines(keepends=True):
            if not line.endswith(b"\n"):
                break
            try:
                row = json.loads(line)
            except ValueError:
                break
            if isinstance(row, dict) and "key" in row:
                self.rows.setdefault(row["key"], row)
            good += len(line)
        if good < len(data):
            with self.path.open("r+b") as f:
                f.truncate(good)

    def __contains__(self, key: str) -> bool:
        return key in self.rows

    def append(self, row: dict[str, Any]) -> None:
        if row["key"] in self.rows:
            return
        self.rows[row["key"]] = row
        self._file.write(json.dumps(row, separators=(",", ":")) + "\n")
        self._file.flush()
        os.fsync(self._file.fileno())

    def close(self) -> None:
        self._file.close()

    def write_parquet(self) -> Path:
        """Every row of the table as DIR/results.parquet (nested fields as JSON text), written atomically."""
        import pyarrow as pa
        import pyarrow.parquet as pq

        rows = [{k: json.dumps(v) if k in _NESTED else v for k, v in r.items()} for r in self.rows.values()]
        out = self.folder / PARQUET
        tmp = out.with_suffix(".parquet.tmp")
        pq.write_table(pa.Table.from_pylist(rows), tmp)
        tmp.replace(out)
        return out
