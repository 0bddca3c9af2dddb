"""The ``tuktuk`` command line: one entry point, one module per subcommand.

``tuktuk`` alone starts the field-test app; ``tuktuk COMMAND --help`` describes each
subcommand. Exit codes: 0 ok, 1 failure, 2 bad input. Bad input is one
line on stderr (what is wrong, what to do), never a traceback.
"""

from __future__ import annotations

import argparse
import importlib
import os
import sys
from typing import Sequence

from tuktuk_tui import __version__
from tuktuk_tui.errors import InputError

__all__ = ["COMMANDS", "main", "build_parser"]

#: Subcommand name -> (module, one-line help). Modules are imported only when used so that
#: ``tuktuk --help`` does not pay for numpy, scipy or Textual.
COMMANDS: dict[str, tuple[str, str]] = {
    "simulate": ("tuktuk_tui.cli.simulate", "run the virtual tuk-tuk on a pseudo-terminal"),
    "record": ("tuktuk_tui.cli.record", "record a session headless from a port"),
    "analyze": ("tuktuk_tui.cli.analyze", "ISO 2631-1 evaluation of a recording or file"),
    "modal": ("tuktuk_tui.cli.modal", "modal report: natural frequencies, modes, check"),
    "tune": ("tuktuk_tui.cli.tune", "tuning report: response surface, damping, band-stop"),
    "report": ("tuktuk_tui.cli.report", "publishable report bundle of a recording"),
    "export": ("tuktuk_tui.cli.export", "export a recording's samples as CSV"),
    "ports": ("tuktuk_tui.cli.ports", "list serial ports (Bluetooth/HC-05 marked)"),
    "segments": ("tuktuk_tui.cli.segments", "segments found from a lap's motion, vs the marks"),
    "shocks": ("tuktuk_tui.cli.shocks", "ISO 2631-5 multiple shocks and the shock table"),
    "pair": ("tuktuk_tui.cli.pair", "scan, pair and trust the HC-05 through BlueZ"),
    "hc05": ("tuktuk_tui.cli.hc05", "set the HC-05 up once over AT mode (baud, name, PIN)"),
    "check": ("tuktuk_tui.cli.check", "rig check before the first lap: go / no-go"),
    "compare": ("tuktuk_tui.cli.compare", "compare setups: differences, intervals, verdicts"),
    "catalog": ("tuktuk_tui.cli.catalog", "Parquet catalog of recordings; SQL queries on it"),
}
APP_MODULE = "tuktuk_tui.cli.app"


class _Parser(argparse.ArgumentParser):
    """An ArgumentParser whose errors are one line and exit code 2."""

    def error(self, message: str) -> None:  # noqa: D401 - argparse API
        self.exit(2, f"{self.prog}: error: {message} (see '{self.prog} --help')\n")


def _load(module: str):
    return importlib.import_module(module)


def build_parser(command: str | None) -> argparse.ArgumentParser:
    """Build the parser for ``command`` (``None``: the app and the list of subcommands)."""
    if command is None:
        epilog = "commands:\n" + "\n".join(
            f"  {name:<10} {help_}" for name, (_, help_) in COMMANDS.items()
        )
        parser = _Parser(
            prog="tuktuk",
            description="Field-test workbench for tuk-tuk suspension ride comfort. "
            "Without a command, starts the field-test app.",
            epilog=epilog + "\n\nRun 'tuktuk COMMAND --help' for a command's options.",
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        parser.add_argument("--version", action="version", version=f"tuktuk {__version__}")
        _load(APP_MODULE).add_arguments(parser)
        return parser
    module_name, help_ = COMMANDS[command]
    module = _load(module_name)
    parser = _Parser(
        prog=f"tuktuk {command}",
        description=(module.__doc__ or help_).strip(),
        formatter_class=argparse.RawDescriptionHelpFormatter,
    )
    module.add_arguments(parser)
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    """Run the command line; return the process exit code."""
    args_list = list(sys.argv[1:] if argv is None else argv)
    command = args_list[0] if args_list and args_list[0] in COMMANDS else None
    rest = args_list[1:] if command else args_list
    prog = f"tuktuk {command}" if command else "tuktuk"
    from analysis.errors import AnalysisInputError

    try:
        parser = build_parser(command)
        args = parser.parse_args(rest)
        module = _load(COMMANDS[command][0] if command else APP_MODULE)
        return int(module.run(args) or 0)
    except (InputError, AnalysisInputError) as exc:
        print(f"{prog}: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"{prog}: interrupted", file=sys.stderr)
        return 130
    except BrokenPipeError:
        # `tuktuk analyze --json x | head`: the reader went away; not an error of ours.
        return 0
    except Exception as exc:  # the last line of defence: one line, not a traceback
        if os.environ.get("TUKTUK_DEBUG"):
            raise
        print(
            f"{prog}: internal error: {type(exc).__name__}: {exc} "
            "(set TUKTUK_DEBUG=1 for the traceback and please report it)",
            file=sys.stderr,
        )
        return 1


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
