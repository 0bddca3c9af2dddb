"""The Textual application: the app, its screens, widgets, dialogs and styles."""
