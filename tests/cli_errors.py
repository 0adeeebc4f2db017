"""The one check of a refused command line the hostile-input tests share: exit 2 and one line
on stderr, ``bem-sheet: error: ...``, with no traceback."""

from __future__ import annotations

from bem_sheet.cli import main


def one_line_exit_2(capsys, argv: list[str]) -> str:
    code = main(argv)
    err = capsys.readouterr().err.strip()
    assert code == 2, (code, err)
    assert err.startswith("bem-sheet: error:") and "\n" not in err and "Traceback" not in err, err
    return err
