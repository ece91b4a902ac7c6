"""``arms-bt eval``: many runs of a task, on long-lived workers, with resumable results, a summary and plots.

jobs (what to run, and the key of each), runner (one job in a worker -> its row), pool (local worker
processes), ray_backend (the same on Ray), store (JSON lines + Parquet), summary (Wilson intervals,
summary.md), plots (matplotlib PNGs), progress, evaluate (the Python API ``evaluate``; the command is arms_bt/commands/eval.py).
"""
