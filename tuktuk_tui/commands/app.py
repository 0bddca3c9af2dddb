"""Start the field-test app (the default when ``tuktuk`` runs without a command).

Placeholder until issue 5 lands the Textual app; it says so instead of pretending.
"""

from __future__ import annotations

import argparse

from tuktuk_tui.errors import InputError


def add_arguments(parser: argparse.ArgumentParser) -> None:
    """The app's own options (none yet)."""


def run(args: argparse.Namespace) -> int:
    """Start the app."""
    raise InputError("the field-test app is not built yet; run 'tuktuk analyze PATH' meanwhile")
