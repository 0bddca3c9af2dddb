"""Widgets of the field-test app: one widget per module, styles in ``tuktuk_tui/ui/tuktuk.tcss``."""
