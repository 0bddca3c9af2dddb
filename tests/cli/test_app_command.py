"""``tuktuk`` (the app's command line): options on the top-level parser, bad input is one line
and exit code 2, never a traceback."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

TUKTUK = Path(sys.executable).with_name("tuktuk")


def _run(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([str(TUKTUK), *args], capture_output=True, text=True, timeout=60)


def test_help_lists_the_app_options():
    done = _run("--help")
    assert done.returncode == 0
    for option in ("--port", "--virtual", "--open RECORDING", "--recordings DIR", "--theme",
                   "--plan", "--route", "--refresh"):
        assert option in done.stdout, option


def test_bad_options_are_one_line_and_exit_2(tmp_path):
    for args, words in (
        (("--open", str(tmp_path / "missing")), "no recording folder"),
        (("--refresh", "50"), "--refresh must be 4..10 Hz"),
        (("--plan", "fast"), "cannot read 'fast'"),
        (("--route", "a, a"), "appears twice"),
        (("--virtual", "--port", "/dev/null"), "not both"),
        (("--theme", "neon"), "invalid choice"),
    ):
        done = _run(*args, "--recordings", str(tmp_path))
        assert done.returncode == 2, (args, done.stderr)
        assert words in done.stderr and len(done.stderr.strip().splitlines()) == 1, done.stderr
        assert "Traceback" not in done.stderr


def test_options_become_app_options(tmp_path):
    from tuktuk_tui.cli import build_parser
    from tuktuk_tui.cli.app import options_from_args

    args = build_parser(None).parse_args(
        ["--port", "socket://localhost:7000", "--baud", "38400", "--recordings", str(tmp_path),
         "--theme", "sun", "--plan", "20 30 x1 350m", "--route", "gate, hill", "--refresh", "8"])
    opts = options_from_args(args)
    assert (opts.port, opts.baud, opts.theme, opts.refresh_hz) == (
        "socket://localhost:7000", 38400, "sun", 8.0)
    assert [lap.expected_s for lap in opts.plan.laps] == [63.0, 42.0]
    assert opts.route.segments == ("gate", "hill") and opts.recordings_dir == tmp_path
