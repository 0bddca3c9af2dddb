"""Route templates: the ordered segments of a test lap that the engineer marks while driving.

The default is the paper's campus loop (section III.C): 4 left curves, 1 right curve and 3 uphill
turns with the straights between them, 16 segments. The order is editable (a comma-separated
line). A segment starts at its mark and ends at the next mark or at the lap's end, as in the
session manifest (acquisition contract), so marking is "the vehicle passes the start of X now".

Examples
--------
>>> route = RouteTemplate.campus_loop()
>>> len(route.segments), route.segments[:3]
(16, ('straight 1', 'left curve 1', 'straight 2'))
>>> route.next_after("left curve 1")
'straight 2'
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Sequence

from tuktuk_tui.errors import InputError

__all__ = ["CAMPUS_LOOP", "RouteTemplate"]

#: The paper's campus route: 4 left curves (L), 1 right curve (R), 3 uphill turns (U), with a
#: straight before each. Its exact order is not published; this one alternates so that no two
#: features touch, and the engineer can reorder it in the app.
CAMPUS_LOOP: tuple[str, ...] = (
    "straight 1", "left curve 1",
    "straight 2", "uphill turn 1",
    "straight 3", "left curve 2",
    "straight 4", "right curve",
    "straight 5", "left curve 3",
    "straight 6", "uphill turn 2",
    "straight 7", "left curve 4",
    "straight 8", "uphill turn 3",
)


@dataclass(frozen=True)
class RouteTemplate:
    """An ordered, non-empty list of unique segment names."""

    name: str
    segments: tuple[str, ...]

    def __post_init__(self) -> None:
        if not self.segments:
            raise InputError("a route needs at least one segment; e.g. 'straight, left curve'")
        if len(set(self.segments)) != len(self.segments):
            seen: set[str] = set()
            dup = next(s for s in self.segments if s in seen or seen.add(s))
            raise InputError(f"segment {dup!r} appears twice in the route; number it ('{dup} 2')")

    @classmethod
    def campus_loop(cls) -> "RouteTemplate":
        """The paper's campus loop (16 segments)."""
        return cls("campus loop", CAMPUS_LOOP)

    @classmethod
    def parse(cls, text: str, name: str = "custom") -> "RouteTemplate":
        """Read a route from a comma-separated line of segment names, in driving order."""
        names = tuple(part.strip() for part in text.split(",") if part.strip())
        for segment in names:
            if len(segment) > 40:
                raise InputError(f"segment name {segment[:20]!r}… is longer than 40 characters")
        return cls(name, names)

    def describe(self) -> str:
        """The comma-separated line that :meth:`parse` reads back."""
        return ", ".join(self.segments)

    def index(self, segment: str) -> int:
        """0-based position of ``segment`` (−1 when it is not in this route)."""
        try:
            return self.segments.index(segment)
        except ValueError:
            return -1

    def next_after(self, segment: str | None) -> str:
        """The segment that follows ``segment``; the first one when nothing is marked yet.

        After the last segment the loop starts again (a lap is a loop).
        """
        if segment is None or self.index(segment) < 0:
            return self.segments[0]
        return self.segments[(self.index(segment) + 1) % len(self.segments)]

    def by_number(self, number: int) -> str:
        """Segment by its 1-based number as shown on screen (digit keys: 1..9, 0 = 10)."""
        if not (1 <= number <= len(self.segments)):
            raise InputError(f"segment {number} does not exist; the route has {len(self.segments)}")
        return self.segments[number - 1]

    def moved(self, segment: str, offset: int) -> "RouteTemplate":
        """A copy with ``segment`` moved ``offset`` places (clamped to the ends)."""
        order = list(self.segments)
        i = self.index(segment)
        if i < 0:
            raise InputError(f"segment {segment!r} is not in the route")
        j = max(0, min(len(order) - 1, i + offset))
        order.insert(j, order.pop(i))
        return RouteTemplate(self.name, tuple(order))

    def with_segments(self, segments: Sequence[str]) -> "RouteTemplate":
        """A copy with another segment order."""
        return RouteTemplate(self.name, tuple(segments))
