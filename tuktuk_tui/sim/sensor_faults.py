"""Rig faults of the virtual tuk-tuk, for ``tuktuk check``: a sensor upside down, a clone part.

``tuktuk simulate --sensor-fault seat:upside-down`` turns the seat sensor over (its y and z
read the opposite sign, so z reads -1 g at rest); ``--sensor-fault diff:clone`` makes the
differential sensor report WHO_AM_I 0x98, as many MPU-6050 clones do (``clone=0x70`` for
another value). Wrong rate and lossy link need no new fault: ``--rate``, ``--dropout``,
``--corrupt`` and ``--link-loss`` exist.

Examples
--------
>>> parse_sensor_fault("diff:clone=0x70")
('diff', 'clone', 112)
"""

from __future__ import annotations

import re
from typing import Sequence

from tuktuk_tui.errors import InputError

__all__ = ["CLONE_WHOAMI", "parse_sensor_fault", "apply_sensor_faults"]

#: WHO_AM_I of a common MPU-6050 clone (a genuine part reads 0x68).
CLONE_WHOAMI = 0x98

_SPEC = re.compile(r"(seat|diff):(upside-down|clone)(?:=(0x[0-9a-fA-F]{1,2}|\d{1,3}))?")


def parse_sensor_fault(spec: str) -> tuple[str, str, int | None]:
    """``SENSOR:FAULT[=VALUE]`` -> (sensor, fault, WHO_AM_I or None); InputError if malformed."""
    m = _SPEC.fullmatch(spec.strip())
    if not m or (m.group(2) == "upside-down" and m.group(3)):
        raise InputError(f"--sensor-fault {spec!r}: write seat:upside-down, diff:upside-down, "
                         "seat:clone or diff:clone=0x70")
    value = None
    if m.group(2) == "clone":
        value = int(m.group(3), 0) if m.group(3) else CLONE_WHOAMI
        if not 0 <= value <= 0xFF or value == 0x68:
            raise InputError(f"--sensor-fault {spec!r}: a clone's WHO_AM_I is a byte other "
                             "than 0x68 (the genuine value)")
    return m.group(1), m.group(2), value


def apply_sensor_faults(model, specs: Sequence[str]) -> None:
    """Set the faults on a :class:`~tuktuk_tui.sim.virtual.VirtualTukTuk`."""
    turned = set(model.upside_down)
    for spec in specs:
        sensor, fault, value = parse_sensor_fault(spec)
        if fault == "upside-down":
            turned.add(sensor)
        else:
            model.whoami[sensor] = value
    model.upside_down = frozenset(turned)
