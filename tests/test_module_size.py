"""Size rules of the code: no module over 500 lines, no function over 80 lines unless a
comment on it says why (a numeric kernel that reads best whole: ``# numeric kernel: ...``).

The allow-lists hold the modules and functions that are over the limits today and are being
split; an entry that is no longer needed fails the test, so the lists only shrink.
"""

from __future__ import annotations

from tests.support.source import PACKAGES, functions, python_files
from tests.support.tools import REPO

MAX_MODULE_LINES = 500
MAX_FUNCTION_LINES = 80

# Modules and functions over the limits that are still being split (none).
LONG_MODULES: set[str] = set()
LONG_FUNCTIONS: set[str] = set()


def _module_lengths() -> dict[str, int]:
    return {p.relative_to(REPO).as_posix(): len(p.read_text(encoding="utf-8").splitlines())
            for p in python_files(*PACKAGES)}


def test_no_module_is_over_500_lines():
    lengths = _module_lengths()
    over = {m: n for m, n in lengths.items() if n > MAX_MODULE_LINES and m not in LONG_MODULES}
    assert not over, f"split these modules by topic (<= {MAX_MODULE_LINES} lines): {over}"


def test_no_function_is_over_80_lines_without_a_reason():
    over = {f.where: f.lines for p in python_files(*PACKAGES) for f in functions(p)
            if f.lines > MAX_FUNCTION_LINES and "numeric kernel" not in f.comments
            and f.where not in LONG_FUNCTIONS}
    assert not over, ("shorten these functions, or say on them why they read best whole "
                      f"('# numeric kernel: ...'): {over}")


def test_the_allow_lists_hold_only_what_is_still_too_long():
    lengths = _module_lengths()
    fixed_modules = {m for m in LONG_MODULES if lengths.get(m, 0) <= MAX_MODULE_LINES}
    long_now = {f.where for p in python_files(*PACKAGES) for f in functions(p)
                if f.lines > MAX_FUNCTION_LINES}
    fixed_functions = LONG_FUNCTIONS - long_now
    assert not fixed_modules and not fixed_functions, (
        f"remove from the allow-lists: {sorted(fixed_modules | fixed_functions)}")


def test_the_size_check_measures_a_function_and_reads_its_reason(tmp_path):
    body = "\n".join(f"    x{i} = {i}" for i in range(MAX_FUNCTION_LINES))
    path = tmp_path / "long.py"
    path.write_text(f"def plain():\n{body}\n\n\n"
                    f"def kernel():\n    # numeric kernel: one pass over the samples\n{body}\n")
    found = {f.where: f for f in functions(path, tmp_path)}
    assert found["long.py::plain"].lines == MAX_FUNCTION_LINES + 1
    assert "numeric kernel" not in found["long.py::plain"].comments
    assert "numeric kernel" in found["long.py::kernel"].comments
