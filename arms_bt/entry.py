"""The ``arms-bt`` console script: signal handlers first, then the command line.

Nothing but the standard library's ``signal``, ``os`` and ``threading`` is
imported before the handlers are in place (arms_bt/interrupts.py); a signal
that arrives before the command's report and recording are open is held and
honoured as soon as they are.
"""

from __future__ import annotations

import os
import sys

from arms_bt import interrupts


def main() -> None:
    interrupts.install()
    from arms_bt.cli import main as cli_main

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
