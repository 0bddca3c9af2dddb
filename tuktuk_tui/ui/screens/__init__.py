"""Screens of the field-test app: connect, live, test plan, route, recordings, reports, help."""
