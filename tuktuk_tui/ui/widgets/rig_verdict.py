"""The rig check's line on the live screen: progress, then GO / NO-GO and what to fix.

It follows a :class:`~tuktuk_tui.fieldtest.rig_watch.RigWatch` on its own timer (4 Hz, cheap:
the watch only looks at its window) and runs the check itself in a thread worker when the
window is full: the numerics never run on the event loop. Hidden when the feed cannot be
checked (a replay). Text from the device goes in as plain :class:`~rich.text.Text`, never as
markup.
"""

from __future__ import annotations

from rich.text import Text
from textual import work

from tuktuk_tui.ui.widgets.quiet_static import QuietStatic

__all__ = ["RigVerdict"]

#: Rows the line may take: the verdict and up to three lines of problems.
MAX_ROWS = 4


class RigVerdict(QuietStatic):
    """One go / no-go line (``-go``, ``-no-go`` classes), and a line per problem below it."""

    DEFAULT_CSS = """
    RigVerdict { height: auto; max-height: 4; display: none; }
    RigVerdict.-shown { display: block; }
    """
    """Intrinsic size only; shown once it follows a watch that can check."""

    watch = None
    """The :class:`~tuktuk_tui.fieldtest.rig_watch.RigWatch` followed."""

    def follow(self, watch) -> None:
        """Start ``watch`` (when its feed can be checked) and show its progress."""
        self.watch = watch
        if not watch.available:
            return
        self.add_class("-shown")
        watch.start()
        self.set_interval(0.25, self.tick)
        self.tick()

    def rerun(self) -> str:
        """Check the rig again (the ``c`` key); returns the line to say."""
        watch = self.watch
        if watch is None or not watch.available:
            return "no rig check on this link (a replay)"
        if watch.busy:
            return "the rig check is running; its verdict comes in a few seconds"
        if watch.feed.open_lap() is not None:
            return "a lap is running; the rig check runs at rest, between laps"
        watch.start()
        self.tick()
        return f"rig check: keep the tuk-tuk still for {watch.seconds:g} s"

    def tick(self) -> None:
        """Poll the watch; start the check's worker when its window is full; redraw."""
        watch = self.watch
        status = watch.poll()
        if watch.ready:
            watch.begin_check()
            self._check(watch)
        colours = self.app.theme_variables
        lines = watch.lines(self.content_size.width or self.app.size.width or 80, MAX_ROWS)
        check = status.check
        go = check is not None and check.go
        self.set_class(check is not None and go, "-go")
        self.set_class(check is not None and not go, "-no-go")
        text = Text(lines[0], style="bold")
        if check is not None:
            word = "GO" if go else "NO-GO"
            at = lines[0].find(word)
            if at >= 0:
                text.stylize(f"bold {colours.get('success' if go else 'error', '')}", at,
                             at + len(word))
        for line in lines[1:]:
            text.append("\n" + line)
        self.show_text(text)

    @work(thread=True, exit_on_error=False, group="rig-check")
    def _check(self, watch) -> None:
        """The check's numerics and its manifest write, off the event loop."""
        watch.run_check()

    def worker_failed(self, worker, error: BaseException) -> None:
        """The app notified the error; the line says the check failed (``c`` tries again)."""
        if worker.group == "rig-check" and self.watch is not None:
            self.watch.failed(f"{type(error).__name__}: {error}")
