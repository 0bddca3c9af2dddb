"""The live screen: traces, spectrum, comfort gauge, link health, recording, lap and segments.

Data rate is not frame rate: the acquisition thread fills a ring buffer and posts
only rare events; this screen pulls a snapshot on its own timer (``refresh_hz``, 5 Hz by
default), downsampled to the plot width, and the widgets redraw themselves. Laps and segment
marks go straight to the session (saved at once, acquisition contract).

The event loop only draws (never blocked > 100 ms, so a key always answers at once). The
spectrum's numerics (running
Welch, peaks) and its plotext build run once a second in a thread worker that posts
:class:`LiveScreen.SpectrumComputed`; the first imports of ``analysis``
(scipy, ≈ 1 s) and the Wk filter design (≈ 50 ms) are warmed in a worker at mount.
"""

from __future__ import annotations

from textual import work
from textual.app import ComposeResult
from textual.binding import Binding
from textual.containers import Horizontal, Vertical
from textual.css.query import NoMatches
from textual.message import Message
from textual.screen import Screen
from textual.widgets import Header, Label
from textual.worker import Worker, WorkerState

from tuktuk_tui.acquire import events as ev
from tuktuk_tui.errors import InputError
from tuktuk_tui.fieldtest.live_feed import LiveFeed
from tuktuk_tui.fieldtest.rig_watch import RigWatch
from tuktuk_tui.safe_text import literal, markup_escape, printable
from tuktuk_tui.ui.widgets.comfort_gauge import ComfortGauge
from tuktuk_tui.ui.widgets.key_footer import KeyFooter
from tuktuk_tui.ui.widgets.lap_panel import LapPanel, LapReading
from tuktuk_tui.ui.widgets.link_health import LinkHealth
from tuktuk_tui.ui.widgets.recording_status import RecordingStatus
from tuktuk_tui.ui.widgets.rig_verdict import RigVerdict
from tuktuk_tui.ui.widgets.segment_strip import SegmentStrip
from tuktuk_tui.ui.widgets.shock_counter import ShockCounter
from tuktuk_tui.ui.widgets.spectrum_plot import SpectrumPlot
from tuktuk_tui.ui.widgets.trace_plot import AXIS_NAMES, TracePlot

__all__ = ["LiveScreen"]

_AXIS_ORDER = (2, 0, 1)  # z first (vertical is what comfort is judged on), then x, y


class LiveScreen(Screen[None]):
    """Streaming from one port (an HC-05, a pty of the virtual tuk-tuk, a URL)."""

    TITLE = "Live"
    BINDINGS = [
        Binding("l", "start_lap", "Lap start"),
        Binding("e", "end_lap", "Lap end"),
        Binding("space", "next_segment", "Next seg", priority=True),
        Binding("u", "undo_mark", "Undo mark"),
        Binding("a", "cycle_axis", "Axis"),
        Binding("f", "freeze", "Freeze"),
        Binding("r", "toggle_recording", "Record"),
        Binding("p", "plan", "Plan"),
        Binding("g", "route", "Route"),
        Binding("o", "recordings", "Recordings"),
        Binding("d", "disconnect", "Disconnect"),
        Binding("c", "rig_check", "Rig check", show=False),
        *[Binding(str(n % 10), f"jump_segment({n})", f"Segment {n}", show=False)
          for n in range(1, 11)],
    ]
    """One key per action; digits 1–9, 0 (= 10) jump to a segment."""

    class SpectrumComputed(Message):
        """A new live spectrum and its picture, made by the spectrum worker."""

        def __init__(self, spectrum, picture, note: str = "") -> None:
            super().__init__()
            self.spectrum = spectrum
            self.picture = picture
            self.note = note
            """What is shown, or why nothing is (``spectrum`` is ``None``)."""

    def __init__(self, port: str, *, baud: int = 115200, virtual: bool = False,
                 feed: LiveFeed | None = None, name: str | None = None,
                 id: str | None = None, classes: str | None = None) -> None:
        super().__init__(name=name, id=id, classes=classes)
        self.port = port
        self.baud = baud
        self.virtual = virtual
        self.feed = feed
        self.frozen = False
        self.axis = 2
        self.message = ""
        self.link_outage = False
        """From a link loss until its gap is recorded (samples flow again)."""
        self._spectrum_shown = None
        self._gc_frozen = False
        self._spectrum_worker: Worker | None = None
        self._view = None
        # set before the header mounts: its title watcher would race a fast screen switch
        self.sub_title = printable(f"{port} @ {baud}" + (" (virtual tuk-tuk)" if virtual else ""))

    def compose(self) -> ComposeResult:
        """Two rows of plots with side panels, the segment strip, the footer."""
        yield Header(icon="")
        with Horizontal(id="live-top"):
            yield TracePlot(id="traces")
            with Vertical(id="live-side-top", classes="side"):
                yield ComfortGauge(id="gauge", classes="panel")
                yield LapPanel(id="lap", classes="panel")
        with Horizontal(id="live-bottom"):
            yield SpectrumPlot(id="spectrum")
            with Vertical(id="live-side-bottom", classes="side"):
                yield LinkHealth(id="health", classes="panel")
                yield RecordingStatus(id="recording", classes="panel")
                yield ShockCounter(id="shocks", classes="panel")
        yield SegmentStrip(id="segments")
        yield RigVerdict(id="rig-verdict")
        yield Label("", id="live-message")
        yield KeyFooter(compact=True)

    # -- lifecycle: start the producer in on_mount, stop it in on_unmount ---------------------
    def on_mount(self) -> None:
        """Open the port and start the redraw timer."""
        opts = self.app.options
        if self.feed is None:
            self.feed = LiveFeed(self.port, baud=self.baud, target=self,
                                 recordings_dir=opts.recordings_dir, vehicle=opts.vehicle,
                                 window_s=opts.window_s, disk_free=opts.disk_free)
        self.app.field_test.attach(self.feed, drive=self.drive)
        try:
            self.feed.start()
        except InputError as exc:
            self.say(str(exc))
        self.query_one(RigVerdict).follow(
            RigWatch(self.feed, drive=self.drive if self.virtual else None))
        ring = self.feed.ring
        if ring is not None and len(ring):
            self.feed.warm_up()  # data already there (a replay): its numbers at once
        else:
            self.feed.begin_warm_up()
            self._warm_up(self.feed)
        self.redraw()
        period = 1.0 / max(1.0, min(10.0, opts.refresh_hz))
        self.set_interval(period, self.redraw_tick)
        # The spectrum (1 Hz) on its own timer, half a period after the traces, so that its
        # picture lands on a frame of its own.
        self.set_timer(period / 2, lambda: self.set_interval(1.0, self.redraw_spectrum))
        # Data already in the ring (a replay) gets its spectrum before the first frame.
        if self.feed.ring is not None and len(self.feed.ring):
            self.show_spectrum(self.feed.spectrum())

    @work(thread=True, exit_on_error=False, group="warm-up")
    def _warm_up(self, feed: LiveFeed) -> None:
        """Import ``analysis`` and design the Wk filter at the default rate off the event loop
        (the filter designs are cached, so the feed's own evaluator is then built in a moment)."""
        feed.warm_up()

    def redraw_spectrum(self) -> None:
        """Recompute (at most once a second) and draw the spectrum unless frozen, in a worker.

        One worker at a time: a thread worker cannot be cancelled, and two would share the
        plot's private figure.
        """
        if self.feed is None or self.frozen:
            return
        if self._spectrum_worker is not None and not self._spectrum_worker.is_finished:
            return  # the last one is still at it (a loaded machine): skip this second
        plot = self.query_one(SpectrumPlot)
        self._spectrum_worker = self._compute_spectrum(
            self.feed, plot, (plot.size.width, plot.size.height), plot.plotext_theme())

    @work(thread=True, exit_on_error=False, group="spectrum")
    def _compute_spectrum(self, feed: LiveFeed, plot: SpectrumPlot, size: tuple[int, int],
                          theme: str) -> None:
        """The spectrum worker: running Welch + peaks, then the plotext picture; posts them."""
        spectrum = feed.spectrum()
        if spectrum is None:
            self.post_message(self.SpectrumComputed(None, None, feed.spectrum_note()))
            return
        if spectrum is self._spectrum_shown:
            return
        s = spectrum
        picture = plot.prepare(s.frequency_hz, s.seat, s.diff, s.sprung_hz, s.unsprung_hz,
                               sprung_range_hz=s.sprung_range_hz,
                               unsprung_range_hz=s.unsprung_range_hz,
                               size=size, theme=theme, note=s.note)
        self.post_message(self.SpectrumComputed(spectrum, picture, s.note))

    def on_live_screen_spectrum_computed(self, message: SpectrumComputed) -> None:
        """Show the worker's spectrum (unless the plots were frozen meanwhile)."""
        if self.frozen:
            return
        if message.spectrum is None:
            plot = self.query_one(SpectrumPlot)
            if self._spectrum_shown is not None or plot.caption != message.note:
                self._spectrum_shown = None
                plot.waiting(message.note)
            return
        self.show_spectrum(message.spectrum, message.picture)

    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        """A failed spectrum or warm-up says why on the message line; the live view goes on."""
        if event.state == WorkerState.ERROR and event.worker.group in ("spectrum", "warm-up"):
            self.say(f"{event.worker.group}: {event.worker.error}")

    def show_spectrum(self, spectrum, picture=None) -> None:
        """Draw ``spectrum`` (a :class:`SpectrumView`) unless it is the one shown already."""
        if spectrum is not None and spectrum is not self._spectrum_shown:
            if not self._gc_frozen:
                import gc

                # The first spectrum means scipy, the evaluators and the plots are loaded and
                # built (lazily, after the app's own gc.freeze): move them out of the cyclic
                # collector's reach as well. Full collections scanning them stalled the event
                # loop for up to 100 ms (bench/bench_app.py, "gc generation 2").
                gc.freeze()
                self._gc_frozen = True
            self._spectrum_shown = s = spectrum
            self.query_one(SpectrumPlot).show(s.frequency_hz, s.seat, s.diff,
                                              s.sprung_hz, s.unsprung_hz,
                                              sprung_range_hz=s.sprung_range_hz,
                                              unsprung_range_hz=s.unsprung_range_hz,
                                              picture=picture, note=s.note)

    def on_unmount(self) -> None:
        """Close the port and the session."""
        if self.feed is not None:
            self.app.field_test.detach(self.feed)
            self.feed.stop()

    # -- redraw (timer) ---------------------------------------------------------------------
    def redraw_tick(self) -> None:
        """The redraw timer: the traces now, the panels once that frame is drawn.

        Two short turns of the event loop instead of one long one: a frame that repaints the
        traces and four panels at once was the longest stall left (bench/bench_app.py); the
        panels follow one frame later, the traces' latency is unchanged.
        """
        self.redraw(panels=False)
        self.call_after_refresh(self.redraw_panels)

    def redraw(self, *, panels: bool = True) -> None:
        """Pull a snapshot and update every widget (never called per sample); ``panels=False``
        leaves the side panels to :meth:`redraw_panels`."""
        feed = self.feed
        if feed is None:
            return
        self._view = view = feed.view(self.axis, spectrum=False)
        if not self.frozen:
            self.query_one(TracePlot).show(view.t, view.seat, view.diff)
        if panels:
            self.redraw_panels()

    def redraw_panels(self) -> None:
        """The comfort gauge, link, recording, lap and segment panels from the last snapshot."""
        view = self._view
        if view is None or not self.is_mounted:
            return
        try:
            self.query_one(ComfortGauge).show(view.comfort)
            self.query_one(LinkHealth).show(view.link)
            self.query_one(RecordingStatus).show(view.recording)
            self.query_one(ShockCounter).show(view.shocks)
            self.query_one(LapPanel).show(self.lap_reading())
            self.query_one(SegmentStrip).show(self.app.route, self.current_segment())
        except NoMatches:
            return  # the screen is being dismissed: its widgets are going away

    def lap_reading(self) -> LapReading:
        """The lap panel's figures from the field test (session and plan)."""
        field = self.app.field_test
        plan, route = field.plan, field.route
        laps = field.laps()
        done = sum(1 for s in plan.states(laps) if s.done)
        pending = plan.next_pending(laps)
        next_label = pending.label if pending else "plan complete"
        progress = field.progress()
        if progress is None:
            return LapReading("", None, None, None, route.segments[0], next_label, done,
                              len(plan.laps))
        segment = progress.segment
        number = route.index(segment) + 1 if segment else None
        return LapReading(progress.planned.label, progress.timing, segment, number,
                          route.next_after(segment), next_label, done, len(plan.laps))

    def current_segment(self) -> str | None:
        """Name of the last segment marked in the open lap."""
        return self.app.field_test.current_segment()

    def drive(self, speed_kmh: float | None) -> None:
        """Tell the virtual tuk-tuk this screen reads to drive at the lap's speed (``None``:
        its idle speed between laps); a real vehicle is driven by its driver."""
        simulator = getattr(self.app, "simulator", None)
        if self.virtual and simulator is not None and simulator.port == self.port:
            simulator.set_speed(speed_kmh)

    def say(self, text: str) -> None:
        """One message line above the footer (errors, confirmations)."""
        self.message = text
        self.query_one("#live-message", Label).update(literal(text))

    # -- feed events (posted by the producer thread) -------------------------------------------
    def on_live_feed_link_changed(self, message: LiveFeed.LinkChanged) -> None:
        """Link opened / lost / reconnected, a gap recorded: say it; the lap goes on.

        An outage lasts from the loss until the gap is recorded (samples flow again): the
        port reopening says nothing of the radio (a silent HC-05 reopens at once, every
        second of a drop), and a vanished port (rfcomm, a pty) fails to open meanwhile; both
        would hide "reconnecting" on the one message line.
        """
        event = message.event
        if isinstance(event, ev.LinkLost):
            self.link_outage = True
            # the port's reason only when it fits the one message line (the link panel
            # shows it too)
            said = "link lost: reconnecting… the lap goes on, the gap is marked"
            full = f"{said} ({event.reason})"
            self.say(full if len(full) <= self.app.size.width else said)
        elif isinstance(event, ev.GapRecorded):
            self.link_outage = False
            self.say(f"link gap {event.short}")
        elif isinstance(event, ev.LostFramesCapped):
            self.say(event.short)
        elif self.link_outage:
            pass
        elif isinstance(event, (ev.LinkOpened, ev.LinkReconnected)):
            self.say(f"link up {event.label}: {event.url}")
        elif isinstance(event, ev.OpenFailed):
            self.say(f"link connecting {event.reason}")
        self.redraw()

    def on_live_feed_recording_stopped(self, message: LiveFeed.RecordingStopped) -> None:
        """Disk full or a write error: recording stopped, the live view goes on."""
        self.say(f"RECORDING STOPPED: {message.reason}. Live view continues; free space and press r.")
        self.app.notify(markup_escape(message.reason), title="recording stopped",
                        severity="error", timeout=10)

    # -- actions ----------------------------------------------------------------------------
    def _guarded(self, action, *args) -> None:
        try:
            action(*args)
        except InputError as exc:
            self.say(str(exc))
            self.app.bell()
        self.redraw()

    def _field(self, action, *args) -> None:
        """Run a field-test action; its line goes to the message line."""
        def run() -> None:
            self.say(action(*args))
        self._guarded(run)

    def action_start_lap(self) -> None:
        """Start the next pending lap of the plan (recording starts if it was off)."""
        self._field(self.app.field_test.start_lap)

    def action_end_lap(self) -> None:
        """End the lap in progress."""
        self._field(self.app.field_test.end_lap)

    def action_next_segment(self) -> None:
        """The vehicle passes the start of the next segment now."""
        self._field(self.app.field_test.next_segment)

    def action_jump_segment(self, number: int) -> None:
        """Mark segment ``number`` (digits 1–9, 0 = 10) as starting now."""
        self._field(self.app.field_test.jump_segment, number)

    def action_undo_mark(self) -> None:
        """Remove the last segment mark of the open lap."""
        self._field(self.app.field_test.undo_mark)

    def action_cycle_axis(self) -> None:
        """z → x → y traces."""
        self.axis = _AXIS_ORDER[(_AXIS_ORDER.index(self.axis) + 1) % 3]
        self.query_one(TracePlot).axis = self.axis
        self.say(f"traces show the {AXIS_NAMES[self.axis]} axis")
        self.redraw()

    def action_freeze(self) -> None:
        """Freeze or unfreeze the plots (recording and comfort go on)."""
        self.frozen = not self.frozen
        self.set_class(self.frozen, "-frozen")
        self.say("plots FROZEN (f resumes); recording goes on" if self.frozen else "plots live")

    def action_toggle_recording(self) -> None:
        """Start or stop recording to a session folder."""
        def toggle() -> None:
            if self.feed.recording:
                if self.feed.open_lap() is not None:
                    raise InputError("a lap is running; e ends it before recording stops")
                self.feed.stop_recording()
                self.say("recording stopped; the session is saved")
            else:
                name = self.feed.start_recording()
                self.say(f"recording to {name}")
        self._guarded(toggle)

    def action_rig_check(self) -> None:
        """Check the rig again (at rest): sensors, mounting, noise, rate, link."""
        self.say(self.query_one(RigVerdict).rerun())

    def action_plan(self) -> None:
        """The test plan (done and pending laps, editable)."""
        from tuktuk_tui.ui.screens.plan import PlanScreen

        self.app.push_screen(PlanScreen())

    def action_route(self) -> None:
        """The route template (segment order, editable) and this lap's marks."""
        from tuktuk_tui.ui.screens.route import RouteScreen

        self.app.push_screen(RouteScreen())

    def action_recordings(self) -> None:
        """Browse recordings (live keeps streaming underneath)."""
        from tuktuk_tui.ui.screens.recordings import RecordingsScreen

        self.app.push_screen(RecordingsScreen())

    def action_disconnect(self) -> None:
        """Back to the connect screen (asks first when a lap runs)."""
        from tuktuk_tui.ui.dialogs.confirm import ConfirmDialog

        def answer(yes: bool | None) -> None:
            if yes:
                self.dismiss(None)

        if self.feed is not None and self.feed.open_lap() is not None:
            self.app.push_screen(ConfirmDialog("A lap is running. End it and disconnect?"),
                                 answer)
        else:
            self.dismiss(None)
