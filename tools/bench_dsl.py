"""Print the figures of the task-language issue: front-end speed, `arms-bt check` start-up, fuzzing rate.

    python tools/bench_dsl.py [--repeat 20] [--cases 300]

- parse + check + compile (expand every task, compile_task) of a generated
  200-line task file and of every file in tasks/, the median of --repeat
  runs, beside lark's bare parse of the same text (the grammar alone, no
  recovery, no AST, no checks) as the baseline;
- the wall time of ``arms-bt check FILE`` as a new process, beside a bare
  ``python -c pass`` start;
- fuzz cases per second, generated (from_lark on the grammar) and mutated
  (copies of tasks/ files), running exactly the bodies of the property tests
  for --cases examples each, and how many of each CI runs (with the seconds
  that takes at that rate).

Single-threaded; wall clock on this machine. Needs the test extra (hypothesis).
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "tests" / "dsl"))

from arms_bt.dsl import check_source, expand_task  # noqa: E402
from arms_bt.dsl.parser import get_parser, parse_source  # noqa: E402
from arms_bt.executive.tree import compile_task  # noqa: E402

TARGET_FRONT_END_MS = 50.0
TARGET_CHECK_S = 1.0


def two_hundred_lines() -> str:
    """A 200-line task file using every construct: comments, defines, calls, choose with routes, options."""
    lines = ['# A generated file for tools/bench_dsl.py: 200 lines, every construct.', 'scene "tabletop"', "",
             "define take(x, hand) {", "    beh power_grasp(x) arm hand with max_candidates=8", "}", "",
             "define move(x, onto, hand) {", "    linked {", "        take(x, hand)",
             "        beh place(x, onto) arm hand with tolerance=5mm", "    } with timeout=2s", "}", ""]
    k = 0
    while len(lines) < 200 - 16:
        lines += [f"task t{k} {{", "    estimate with timeout=500ms", "    choose {", "        route right_hand {",
                  "            move(block, tray, right) with retry=2", "        }", "        route left_hand {",
                  "            # the other hand", "            beh power_grasp(block) arm left",
                  "            beh place(block, tray) arm left with tolerance=0.01m", "        } with max_candidates=4",
                  "        linked {", "            beh power_grasp(block)", "            beh place(block, table)",
                  "        }", "    } with tolerance=1cm", "    seq {", "        beh power_grasp(block) arm right",
                  "        beh place(block, tray) with timeout=750ms", "    } with retry=1", "}", ""]
        k += 1
    while len(lines) < 200:
        lines.append("# padding")
    return "\n".join(lines[:200]) + "\n"


def median_ms(fn: Callable[[], object], repeat: int) -> float:
    fn()  # warm: the parser is built once per process
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times) * 1000


def front_end(source: str, path: Path) -> None:
    result = check_source(source, path)
    assert result.ok and result.program is not None, [d.message for d in result.diagnostics]
    for task in result.program.tasks:
        compile_task(expand_task(result.program, task.name.text))


def front_end_row(label: str, source: str, path: Path, repeat: int) -> str:
    lark_ms = median_ms(lambda: get_parser().parse(source), repeat)
    parse_ms = median_ms(lambda: parse_source(source, path), repeat)
    total_ms = median_ms(lambda: front_end(source, path), repeat)
    lines = source.count("\n")
    return f"  {label:<28} {lines:>5} {lark_ms:>9.2f} {parse_ms:>9.2f} {total_ms:>13.2f} {total_ms / lark_ms:>7.1f}x"


def wall_s(cmd: list[str], repeat: int) -> float:
    times = []
    for _ in range(repeat):
        t = time.perf_counter()
        subprocess.run(cmd, check=True, capture_output=True)
        times.append(time.perf_counter() - t)
    return statistics.median(times)


def fuzz_rate(cases: int) -> tuple[float, float, int, int]:
    """(generated per second, mutated per second, generated in CI, mutated in CI)."""
    import test_properties as tp
    from fuzz_support import MUTATIONS, PROGRAMS, TASKS
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    quick = settings(max_examples=cases, deadline=None, database=None,
                     suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])
    generated_body = tp.test_generated_programs.hypothesis.inner_test  # type: ignore[attr-defined]
    mutated_body = tp.test_mutated_task_files.hypothesis.inner_test  # type: ignore[attr-defined]

    @quick
    @given(PROGRAMS)
    def generated(source: str) -> None:
        generated_body(source)

    @quick
    @given(st.sampled_from(TASKS), MUTATIONS)
    def mutated(path: Path, mutations: list) -> None:  # type: ignore[type-arg]
        mutated_body(path, mutations)

    rates = []
    for run in (generated, mutated):
        t = time.perf_counter()
        run()
        rates.append(cases / (time.perf_counter() - t))
    return rates[0], rates[1], tp.EXAMPLES, tp.PER_FILE * len(TASKS)


def outcomes() -> str:
    """What the timed fuzz cases did (every case hypothesis ran, shrinking included, if any)."""
    from fuzz_support import COUNTS

    parts = []
    for kind, c in COUNTS.items():
        total = c.compiled + c.diagnosed
        parts.append(f"{kind}: {c.diagnosed / total:.0%} located errors, {c.compiled / total:.0%} clean ({c.trees} trees)")
    return "; ".join(parts)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--repeat", type=int, default=20, help="runs per front-end figure (median)")
    p.add_argument("--cases", type=int, default=300, help="fuzz cases timed, of each kind")
    args = p.parse_args()
    tasks = sorted((ROOT / "tasks").glob("*.task"))
    print(f"arms-bt task language, {os.cpu_count()} CPUs, Python {sys.version.split()[0]}")
    print(f"\nfront end: parse + check + compile, median of {args.repeat} (target <= {TARGET_FRONT_END_MS:.0f} ms "
          "for 200 lines); baseline: lark's bare parse")
    print(f"  {'file':<28} {'lines':>5} {'lark ms':>9} {'parse ms':>9} {'+check+compile':>13} {'ratio':>8}")
    print(front_end_row("generated 200-line file", two_hundred_lines(), ROOT / "tasks" / "generated.task", args.repeat))
    for path in tasks:
        print(front_end_row(f"tasks/{path.name}", path.read_text(encoding="utf-8"), path, args.repeat))

    exe = Path(sys.executable).with_name("arms-bt")
    command = [str(exe)] if exe.exists() else [sys.executable, "-m", "arms_bt"]
    bare = wall_s([sys.executable, "-c", "pass"], 5)
    print(f"\narms-bt check FILE, a new process, median of 5 (target <= {TARGET_CHECK_S:.0f} s); "
          f"baseline: python -c pass {bare:.3f} s")
    for path in tasks:
        print(f"  tasks/{path.name:<22} {wall_s([*command, 'check', str(path)], 5):.3f} s")

    gen_rate, mut_rate, gen_ci, mut_ci = fuzz_rate(args.cases)
    print(f"\nfuzzing, the property tests' own bodies, {args.cases} cases each (generation included)")
    print(f"  generated (from_lark, checked as is and with names by role: compile, render, tick): "
          f"{gen_rate:.0f} cases/s; CI runs {gen_ci} (~{gen_ci / gen_rate:.0f} s)")
    print(f"  mutated copies of tasks/ (check; compile, render, tick when still valid; fmt):     "
          f"{mut_rate:.0f} cases/s; CI runs {mut_ci} (~{mut_ci / mut_rate:.0f} s)")
    print(f"  outcomes: {outcomes()}")
    print("  more: ARMS_BT_DSL_EXAMPLES=20000 python -m pytest tests/dsl/test_properties.py")


if __name__ == "__main__":
    main()
