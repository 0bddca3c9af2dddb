"""tuktuk: field-test workbench for tricycle suspension ride comfort.

The application package: acquisition (link, decoder, virtual tuk-tuk), sessions and
recordings, the Textual UI and the command line. All numerics live in the pure
``analysis`` package, which never imports this one.
"""

__version__ = "0.1.0"
