"""The field-test app: a thin :class:`~textual.app.App` that wires screens, themes and workers.

Screens live in ``tuktuk_tui/ui/screens/``, widgets in ``tuktuk_tui/ui/widgets/``, dialogs in
``tuktuk_tui/ui/dialogs/``, styles in ``tuktuk_tui/ui/tuktuk.tcss``. The app itself holds only the
options, the themes, the command-palette entries (every active key binding) and the single place
where worker failures are turned into a notification.
"""

from __future__ import annotations

import shutil
from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable, Iterable

from textual.app import App, SystemCommand
from textual.binding import Binding
from textual.screen import Screen
from textual.theme import Theme
from textual.worker import Worker, WorkerState

from tuktuk_tui.fieldtest.field_test import FieldTest
from tuktuk_tui.fieldtest.plan import TestPlan
from tuktuk_tui.fieldtest.route import RouteTemplate
from tuktuk_tui.safe_text import markup_escape

__all__ = ["AppOptions", "TuktukApp", "THEMES"]

#: Default theme and the high-contrast one for sunlight: black on white, saturated
#: status colours, no translucent panels.
THEMES: dict[str, Theme] = {
    "dark": Theme(
        name="tuktuk-dark", primary="#4FA3E0", secondary="#8E7CC3", accent="#F5A623",
        warning="#F5C400", error="#FF5050", success="#3CC85A",
        background="#101418", surface="#181E24", panel="#222A32", dark=True,
    ),
    "sun": Theme(
        name="tuktuk-sun", primary="#0030C0", secondary="#600090", accent="#A04000",
        warning="#A06000", error="#C00000", success="#006000",
        foreground="#000000", background="#FFFFFF", surface="#FFFFFF", panel="#E0E0E0",
        boost="#D0D0D0", dark=False, text_alpha=1.0,
    ),
}


def _disk_free(path: Path) -> int:
    """Free bytes on the file system that holds ``path`` (or its nearest existing parent)."""
    probe = path
    while not probe.exists() and probe != probe.parent:
        probe = probe.parent
    return shutil.disk_usage(probe).free


@dataclass
class AppOptions:
    """Everything the app needs from the command line, and the seams tests use.

    ``disk_free``, ``list_ports`` and ``refresh_hz`` are injectable so snapshot tests show no machine-dependent
    text and the benchmark can vary the redraw rate.
    """

    port: str | None = None
    baud: int = 115200
    virtual: bool = False
    open_recording: Path | None = None
    recordings_dir: Path = Path("recordings")
    theme: str = "dark"
    refresh_hz: float = 5.0
    window_s: float = 10.0
    plan: TestPlan = field(default_factory=TestPlan.default)
    route: RouteTemplate = field(default_factory=RouteTemplate.campus_loop)
    vehicle: str = "tuktuk"
    disk_free: Callable[[Path], int] = _disk_free
    list_ports: Callable[[], list] | None = None
    """Port discovery (default :func:`tuktuk_tui.device.link.list_ports`); snapshots pass a fixed list."""
    simulate_args: tuple[str, ...] = ()
    """Extra arguments for ``tuktuk simulate`` when the virtual tuk-tuk starts."""
    resume: bool = False
    """Continue the newest interrupted recording on the first connection (``--resume``)."""


class TuktukApp(App[None]):
    """The tuktuk field-test app (``tuktuk`` with no subcommand)."""

    CSS_PATH = "tuktuk.tcss"
    TITLE = "tuktuk"
    SUB_TITLE = "ride comfort field test"

    BINDINGS = [
        Binding("question_mark,f1", "help", "Help"),
        Binding("f2", "toggle_contrast", "Contrast"),
        Binding("ctrl+q", "quit", "Quit", priority=True),
    ]
    """App-wide keys; each screen adds its own (all listed in the footer and the palette)."""

    def __init__(self, options: AppOptions | None = None) -> None:
        super().__init__()
        self.options = options or AppOptions()
        self.field_test = FieldTest(self.options.plan, self.options.route)
        """The plan, the route and the lap actions every screen calls."""
        for theme in THEMES.values():
            self.register_theme(theme)
        self.theme = THEMES.get(self.options.theme, THEMES["dark"]).name
        self.simulator = None
        """The virtual tuk-tuk child process, when the connect screen started one."""

    @property
    def plan(self) -> TestPlan:
        """The field test's plan."""
        return self.field_test.plan

    @plan.setter
    def plan(self, plan: TestPlan) -> None:
        self.field_test.plan = plan

    @property
    def route(self) -> RouteTemplate:
        """The field test's route template."""
        return self.field_test.route

    @route.setter
    def route(self, route: RouteTemplate) -> None:
        self.field_test.route = route

    def on_mount(self) -> None:
        """Open the first screen the options ask for."""
        import gc

        from tuktuk_tui.ui.screens.connect import ConnectScreen

        # Textual, Rich, numpy and scipy are loaded by now: move their objects out of the
        # cyclic collector's reach, so a full collection during streaming scans only what
        # the live view allocates (shorter event-loop stalls, bench/bench_app.py).
        gc.freeze()
        self.push_screen(ConnectScreen())
        if self.options.open_recording is not None:
            from tuktuk_tui.ui.screens.reports import ReportsScreen

            # after the connect screen has composed (its header would miss its title otherwise)
            self.call_after_refresh(self.push_screen, ReportsScreen(self.options.open_recording))
        # --virtual and --port are acted on by the connect screen once it is up

    def on_resize(self, event) -> None:
        """Below 80×24 one clear "terminal too small" screen lies over the others."""
        from tuktuk_tui.ui.screens.too_small import TooSmallScreen, too_small

        if too_small(event.size.width, event.size.height) and not any(
                isinstance(screen, TooSmallScreen) for screen in self.screen_stack):
            self.push_screen(TooSmallScreen())

    def on_unmount(self) -> None:
        """Stop the virtual tuk-tuk with the app (screens stop their own feeds)."""
        if self.simulator is not None:
            self.simulator.stop()
            self.simulator = None

    def watch_theme(self, theme: str) -> None:
        """Mark the high-contrast theme with a class so the stylesheet can thicken rules."""
        self.set_class(theme == THEMES["sun"].name, "-sun")

    # -- actions ---------------------------------------------------------------------------
    def action_help(self) -> None:
        """Show the keys of the current screen and of the app."""
        from tuktuk_tui.ui.screens.help import HelpScreen

        if not isinstance(self.screen, HelpScreen):
            self.push_screen(HelpScreen(self.screen))

    async def action_quit(self) -> None:
        """Quit, asking first while a lap runs (as ``d`` does): the lap is ended and saved."""
        from tuktuk_tui.ui.dialogs.confirm import ConfirmDialog

        if self.field_test.open_lap() is None:
            self.exit()
            return
        if isinstance(self.screen, ConfirmDialog):
            return  # already asking

        def answer(yes: bool | None) -> None:
            if yes:
                self.exit()

        self.push_screen(ConfirmDialog("A lap is running. End it and quit?"), answer)

    def action_toggle_contrast(self) -> None:
        """Switch between the default and the high-contrast (sunlight) theme."""
        sun = THEMES["sun"].name
        self.theme = THEMES["dark"].name if self.theme == sun else sun

    # -- command palette: every key binding of the screen is a command -------------------------
    def get_system_commands(self, screen: Screen) -> Iterable[SystemCommand]:
        """Every active key binding as a palette command, then Textual's own."""
        seen: set[str] = set()
        for key, active in screen.active_bindings.items():
            binding = active.binding
            if not binding.description or binding.action in seen:
                continue
            seen.add(binding.action)
            display = self.get_key_display(binding)
            yield SystemCommand(
                # "(l)", not "[l]": the palette reads titles as markup, where "[l]" is a tag
                # and would not show
                f"{binding.description} ({display})",
                binding.tooltip or f"key: {display}",
                _bound_runner(active.node, binding.action),
            )
        yield from super().get_system_commands(screen)

    # -- the one place worker failures are handled ---------------------------------------------
    def on_worker_state_changed(self, event: Worker.StateChanged) -> None:
        """Workers started by the app itself."""
        self.worker_state_changed(event)

    def worker_state_changed(self, event: Worker.StateChanged) -> None:
        """Turn any worker's error into one clear notification; the app goes on.

        Screens forward their workers' events here (see ``screens/base.py``)."""
        if event.state == WorkerState.ERROR and event.worker.error is not None:
            error = event.worker.error
            self.notify(markup_escape(f"{event.worker.group}: {error}"), title="could not finish",
                        severity="error", timeout=8)
            node = event.worker.node
            handler = getattr(node, "worker_failed", None)
            if callable(handler):
                handler(event.worker, error)


def _bound_runner(node, action: str):
    """A zero-argument callback that runs ``action`` on the node that bound it."""

    async def run() -> None:
        await node.run_action(action)

    return run
