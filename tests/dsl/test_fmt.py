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


# --- arms-bt fmt ---------------------------------------------------------------------------------------------------

BROKEN = 'scene "tabletop"\ntask t {\n    beh place(block tray)\n}\n'


def _cli(args: list[str]) -> int:
    from arms_bt.commands.cli import main

    return main(args)


def test_fmt_rewrites_in_place_and_says_which_changed(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    messy, clean = tmp_path / "messy.task", tmp_path / "clean.task"
    messy.write_text(MESSY)
    clean.write_text(CANONICAL)
    assert _cli(["fmt", str(messy), str(clean)]) == 0
    assert messy.read_text() == CANONICAL and clean.read_text() == CANONICAL
    err = capsys.readouterr()
    assert err.out == ""
    assert err.err.splitlines() == [f"reformatted {messy}", "1 file reformatted, 1 unchanged"]
    assert _cli(["fmt", str(messy)]) == 0  # idempotent: nothing to do the second time
    assert "0 files reformatted, 1 unchanged" in capsys.readouterr().err
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".")]  # no temporary file left behind


def test_fmt_check_writes_nothing_and_exits_1(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    messy, clean = tmp_path / "messy.task", tmp_path / "clean.task"
    messy.write_text(MESSY)
    clean.write_text(CANONICAL)
    assert _cli(["fmt", "--check", str(messy), str(clean)]) == 1
    assert messy.read_text() == MESSY
    assert capsys.readouterr().err.splitlines() == [f"would reformat {messy}", "1 file would be reformatted, 1 unchanged"]
    assert _cli(["fmt", "--check", str(clean)]) == 0


def test_fmt_syntax_errors_are_located_and_exit_2(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    bad, messy = tmp_path / "bad.task", tmp_path / "messy.task"
    bad.write_text(BROKEN)
    messy.write_text(MESSY)
    for args in (["fmt"], ["fmt", "--check"]):
        assert _cli([*args, str(bad), str(messy)]) == 2  # an input error wins over "would reformat"
        err = capsys.readouterr().err
        assert f"{bad}:3:21: error[E001]" in err and "^^^^" in err and "Traceback" not in err
        assert f"{bad}: not formatted: 1 error(s)" in err
    assert bad.read_text() == BROKEN and messy.read_text() == CANONICAL  # the good file was still formatted


def test_fmt_input_errors(tmp_path, capsys) -> None:  # type: ignore[no-untyped-def]
    latin = tmp_path / "latin.task"
    latin.write_bytes(b'scene "tabletop"\n# caf\xe9\n')
    assert _cli(["fmt", str(latin)]) == 2
    assert f"{latin}:2:6: error[E050]" in capsys.readouterr().err
    assert _cli(["fmt", str(tmp_path / "missing.task")]) == 2
    assert "cannot read" in capsys.readouterr().err
    empty = tmp_path / "empty"
    empty.mkdir()
    assert _cli(["fmt", str(empty)]) == 2
    assert "no .task file" in capsys.readouterr().err


def test_fmt_keeps_line_endings_and_byte_order_mark(tmp_path) -> None:  # type: ignore[no-untyped-def]
    path = tmp_path / "crlf.task"
    path.write_bytes(b"\xef\xbb\xbf" + MESSY.replace("\n", "\r\n").encode())
    assert _cli(["fmt", str(path)]) == 0
    assert path.read_bytes() == b"\xef\xbb\xbf" + CANONICAL.replace("\n", "\r\n").encode()
    assert _cli(["fmt", "--check", str(path)]) == 0


def test_fmt_folder_and_standard_input(tmp_path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    import io
    import sys

    (tmp_path / "sub").mkdir()
    (tmp_path / "sub" / "a.task").write_text(MESSY)
    (tmp_path / "b.task").write_text(CANONICAL)
    (tmp_path / "notes.txt").write_text("not a task")
    assert _cli(["fmt", "--check", str(tmp_path)]) == 1
    assert f"would reformat {tmp_path / 'sub' / 'a.task'}" in capsys.readouterr().err

    class Stdin:
        buffer = io.BytesIO(MESSY.encode())

    monkeypatch.setattr(sys, "stdin", Stdin)
    assert _cli(["fmt", "-"]) == 0
    out = capsys.readouterr()
    assert out.out == CANONICAL and out.err == ""
    Stdin.buffer = io.BytesIO(BROKEN.encode())
    assert _cli(["fmt", "--check", "-"]) == 2
    assert "<stdin>:3:21: error[E001]" in capsys.readouterr().err


def test_fmt_refuses_to_write_what_would_change_the_meaning(tmp_path, capsys, monkeypatch) -> None:  # type: ignore[no-untyped-def]
    from arms_bt.dsl import fmt

    real = fmt._Layout.render

    def lossy(self) -> str:  # type: ignore[no-untyped-def]
        return real(self).replace("tray", "table")

    monkeypatch.setattr(fmt._Layout, "render", lossy)
    path = tmp_path / "messy.task"
    path.write_text(MESSY)
    assert _cli(["fmt", str(path)]) == 3
    assert "internal error" in capsys.readouterr().err
    assert path.read_text() == MESSY


def test_comments_inside_a_statement_stay_separate() -> None:
    source = 'scene  # the scene\n "tabletop"  # tabletop\ntask t { beh place(block, # what\n tray) # where\n}\n'
    formatted = format_program(source)
    assert formatted == ('scene "tabletop"  # the scene\n\n# tabletop\ntask t {\n'
                         "    beh place(block, tray)  # what\n    # where\n}\n")
    assert format_program(formatted) == formatted
