"""The field test: test plan, route segments and the live feed that the screens call."""
