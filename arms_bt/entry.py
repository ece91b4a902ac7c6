"""The one process entry: the ``arms-bt`` console script and ``python -m arms_bt``.

Before anything heavy is imported: one BLAS thread (arms_bt/settings.py says why; a caller's own setting is
kept) and the signal handlers (arms_bt/interrupts.py), so that a signal that arrives before the command's
report and recording are open is held and honoured as soon as they are. Then the command line
(arms_bt/commands/cli.py).
"""

from __future__ import annotations

import os
import sys

from arms_bt import interrupts, settings


def main() -> None:
    settings.one_blas_thread()
    interrupts.install()
    from arms_bt.commands.cli import main as cli_main

    code = cli_main()
    recording = sys.modules.get("arms_bt.observe.recording")
    if recording is not None and recording.writer_stuck():
        # rerun's file writer died (a full disk) and its stream cannot be closed: rerun's own exit handler would
        # wait for it for ever. Everything of ours is written and printed: leave without it.
        sys.stdout.flush()
        sys.stderr.flush()
        os._exit(code)
    sys.exit(code)


if __name__ == "__main__":
    main()
