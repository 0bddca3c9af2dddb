"""Acquisition: the reader thread that owns the port, the ring buffer, the events it reports."""
