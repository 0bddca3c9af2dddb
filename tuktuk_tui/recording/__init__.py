"""Recordings on disk: session folders, their manifest, the one loader, other tools' files, export."""
