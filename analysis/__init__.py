"""Pure numerics for tuktuk: ISO 2631-1, spectra, vehicle models, modal, tuning, reports.

Arrays in, frozen dataclasses out; no I/O, no globals, and never an import of the UI,
Textual or pyserial (``tests/test_foundation.py`` asserts it).
"""

__version__ = "0.1.0"
