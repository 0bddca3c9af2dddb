"""The repository's own files, for the tests that check the code's shape and text."""

from __future__ import annotations

import ast
from dataclasses import dataclass
from pathlib import Path

from tests.support.tools import REPO

__all__ = ["PACKAGES", "Function", "functions", "import_graph", "module_name", "python_files"]

PACKAGES = ("tuktuk_tui", "analysis")


def python_files(*roots: str) -> list[Path]:
    """Every ``.py`` file under these folders of the repository, sorted."""
    return sorted(p for root in roots for p in (REPO / root).rglob("*.py"))


def module_name(path: Path) -> str:
    """``analysis/iso2631/metrics.py`` -> ``analysis.iso2631.metrics`` (a package is its
    ``__init__``)."""
    parts = list(path.relative_to(REPO).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


@dataclass(frozen=True)
class Function:
    """One function or method: where it is, how long it is, and the comments around it."""

    where: str
    lines: int
    comments: str


def functions(path: Path, root: Path = REPO) -> list[Function]:
    """Every function in ``path`` with its length in lines and the text of the comments on
    it (the lines above its ``def`` down to its body's first lines); ``where`` is written
    relative to ``root``."""
    source = path.read_text(encoding="utf-8")
    rows = source.splitlines()
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)):
            first = min([node.lineno] + [d.lineno for d in node.decorator_list])
            head = rows[max(0, first - 4):node.body[0].lineno + 2]
            comments = " ".join(r.split("#", 1)[1] for r in head if "#" in r)
            where = f"{path.relative_to(root).as_posix()}::{node.name}"
            found.append(Function(where, node.end_lineno - node.lineno + 1, comments))
    return found


def _imports(module: str, path: Path, known: set[str]) -> set[str]:
    package = module if path.name == "__init__.py" else module.rpartition(".")[0]

    def resolve(name: str) -> str | None:
        while name and name not in known:
            name = name.rpartition(".")[0]
        return name or None

    deps = set()
    for node in ast.walk(ast.parse(path.read_text(encoding="utf-8"))):
        if isinstance(node, ast.Import):
            deps.update(resolve(a.name) for a in node.names)
        elif isinstance(node, ast.ImportFrom):
            base = node.module or ""
            if node.level:
                up = package.split(".")[:len(package.split(".")) - node.level + 1]
                base = ".".join(up + ([base] if base else []))
            # ``from pkg import sub`` depends on pkg.sub when that is a module, else on pkg
            deps.update(resolve(f"{base}.{a.name}") if f"{base}.{a.name}" in known
                        else resolve(base) for a in node.names)
    deps.discard(None)
    deps.discard(module)
    return deps


def import_graph() -> dict[str, set[str]]:
    """Module -> the project modules it imports (anywhere in it, also inside functions: an
    import deferred into a function is still a dependency of the design)."""
    paths = {module_name(p): p for p in python_files(*PACKAGES)}
    known = set(paths)
    return {m: _imports(m, p, known) for m, p in paths.items()}
