"""The foundation: the wall between ``analysis`` and the UI, and the CLI's contract."""

from __future__ import annotations

import json
import subprocess
import sys

from tuktuk_tui.cli import COMMANDS, main


def test_analysis_imports_neither_textual_nor_pyserial():
    # Import every analysis module in a clean interpreter and look at what came along.
    code = (
        "import importlib, pkgutil, sys, json, analysis\n"
        "for m in pkgutil.walk_packages(analysis.__path__, 'analysis.'):\n"
        "    importlib.import_module(m.name)\n"
        "bad = sorted(n for n in sys.modules if n.split('.')[0] in "
        "{'textual', 'serial', 'tuktuk_tui', 'textual_plotext', 'plotext'})\n"
        "print(json.dumps({'bad': bad, 'n': len([m for m in sys.modules if m.startswith('analysis')])}))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    result = json.loads(out.stdout)
    assert result["bad"] == []
    assert result["n"] >= 2


def test_help_lists_every_command(capsys):
    try:
        main(["--help"])
    except SystemExit as exc:
        assert exc.code == 0
    out = capsys.readouterr().out
    for name in COMMANDS:
        assert name in out


def test_unknown_option_is_one_line_and_exit_2(capsys):
    try:
        code = main(["--no-such-option"])
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "error" in err[0]
