"""One module per ``tuktuk`` subcommand.

Each module has a docstring whose first line is the command's help, and two functions:
``add_arguments(parser)`` and ``run(args) -> int``. Modules import heavy packages inside
``run`` so that ``tuktuk --help`` and unrelated commands start fast.
"""
