"""Modal dialogs with typed results (``ModalScreen[bool]``, ``ModalScreen[str | None]``)."""
