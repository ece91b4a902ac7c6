"""The formatter: canonical layout, comments kept, idempotent, meaning unchanged."""

from __future__ import annotations

import pytest
from dsl_support import DATA, picture

from arms_bt.dsl import format_program
from arms_bt.errors import InputError

MESSY = """# header comment
scene "tabletop"   # the scene
task pick {   # pick it
  estimate
    beh power_grasp(block) arm right with timeout=5s,
       retry=2   # retry twice


  # now place
  seq { beh place(block, tray) } with tolerance=1cm
  choose { route a { take(block, right) }
    beh pinch_grasp(block) # fallback
    # end of choose
  }
}
define take(x, hand) { beh power_grasp(x) arm hand }
# trailing file comment
"""

CANONICAL = """# header comment
scene "tabletop"  # the scene

task pick {  # pick it
    estimate
    beh power_grasp(block) arm right with timeout=5s, retry=2  # retry twice

    # now place
    seq {
        beh place(block, tray)
    } with tolerance=1cm
    choose {
        route a {
            take(block, right)
        }
        beh pinch_grasp(block)  # fallback
        # end of choose
    }
}

define take(x, hand) {
    beh power_grasp(x) arm hand
}

# trailing file comment
"""


def test_canonical_layout() -> None:
    assert format_program(MESSY) == CANONICAL


def test_idempotent() -> None:
    assert format_program(CANONICAL) == CANONICAL


@pytest.mark.parametrize("path", sorted(DATA.glob("*.task")), ids=lambda p: p.name)
def test_formatting_keeps_meaning(path) -> None:  # type: ignore[no-untyped-def]
    source = path.read_text(encoding="utf-8")
    formatted = format_program(source)
    assert picture(formatted) == picture(source)
    assert format_program(formatted) == formatted


def test_syntax_errors_refuse_to_format() -> None:
    with pytest.raises(InputError, match="cannot format") as info:
        format_program('scene "s"\ntask t { beh }\n')
    assert info.value.diagnostics


def test_empty_file() -> None:
    assert format_program("") == ""
    assert format_program("# only a comment\n") == "# only a comment\n"
