"""The virtual tuk-tuk and the simavr firmware harness: they stand where the hardware stands."""
