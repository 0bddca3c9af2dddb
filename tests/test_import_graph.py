"""The import graph of ``tuktuk_tui`` and ``analysis`` has no circle.

A circle means two modules cannot be understood (or tested) one without the other; the data
path reads device -> acquire -> recording -> analysis -> bundle/ui/cli, one way. The
allow-list holds the circles that exist today and are being cut by their owners; an entry
that no longer exists fails the test, so the list only shrinks.
"""

from __future__ import annotations

from tests.support.source import import_graph

# Import circles that still exist (none; an entry must go once its circle is cut).
KNOWN_CIRCLES: set[frozenset[str]] = set()


def circles(graph: dict[str, set[str]]) -> list[frozenset[str]]:
    """The strongly connected components of more than one module (Tarjan, iterative)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on_stack: set[str] = set()
    found: list[frozenset[str]] = []
    for start in graph:
        if start in index:
            continue
        work = [(start, iter(sorted(graph[start])))]
        index[start] = low[start] = len(index)
        stack.append(start)
        on_stack.add(start)
        while work:
            node, children = work[-1]
            child = next(children, None)
            if child is not None:
                if child not in index:
                    index[child] = low[child] = len(index)
                    stack.append(child)
                    on_stack.add(child)
                    work.append((child, iter(sorted(graph.get(child, ())))))
                elif child in on_stack:
                    low[node] = min(low[node], index[child])
                continue
            work.pop()
            if work:
                low[work[-1][0]] = min(low[work[-1][0]], low[node])
            if low[node] == index[node]:
                component = set()
                while True:
                    member = stack.pop()
                    on_stack.discard(member)
                    component.add(member)
                    if member == node:
                        break
                if len(component) > 1:
                    found.append(frozenset(component))
    return found


def test_the_import_graph_has_no_circle():
    new = [sorted(c) for c in circles(import_graph()) if c not in KNOWN_CIRCLES]
    assert not new, f"import circles: {new}"


def test_the_known_circles_still_exist():
    gone = [sorted(c) for c in KNOWN_CIRCLES if c not in circles(import_graph())]
    assert not gone, f"cut already, remove from KNOWN_CIRCLES: {gone}"


def test_a_circle_is_found():
    graph = {"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}, "e": set()}
    assert circles(graph) == [frozenset({"a", "b", "c"})]
