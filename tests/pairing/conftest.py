"""A private D-Bus (Debian's dbus-daemon) with BlueZ served by python-dbusmock, for the pair tests.

``system_bus`` starts a dbus-daemon on a socket in the test's temp folder and points
``DBUS_SYSTEM_BUS_ADDRESS`` at it (dbus-fast's system bus, and so the code under test, follow
that variable). ``bluez`` starts python-dbusmock on it with ``bluez5_hc05_template.py``
(dbusmock's BlueZ 5 template, plus PIN pairing and the serial profile) and one powered adapter
``hci0``; the test then adds modules through :class:`BlueZMock`.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

from tests.support import IN_CI, wait_until

TEMPLATE = Path(__file__).with_name("bluez_hc05_template.py")
HC05 = "98:D3:31:F5:12:34"


@pytest.fixture
def system_bus(tmp_path, monkeypatch):
    """A fresh dbus-daemon used as the system bus; yields its address."""
    if shutil.which("dbus-daemon") is None:  # .ci/run installs it (Debian package dbus)
        if IN_CI:
            pytest.fail("missing tool: dbus-daemon")
        pytest.skip("missing tool: dbus-daemon (apt-get install dbus)")
    socket_path = tmp_path / "system_bus"
    address = f"unix:path={socket_path}"
    daemon = subprocess.Popen(
        ["dbus-daemon", "--config-file=/usr/share/dbus-1/session.conf", "--nofork",
         f"--address={address}", "--print-address"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    line = daemon.stdout.readline().strip()
    if not line:
        daemon.kill()
        pytest.fail(f"dbus-daemon did not start: {daemon.stderr.read()}")
    monkeypatch.setenv("DBUS_SYSTEM_BUS_ADDRESS", address)
    yield address
    daemon.terminate()
    daemon.wait(5)


class BlueZMock:
    """Control of the dbusmock BlueZ: add modules, move them away, switch the adapter."""

    def __init__(self, address: str) -> None:
        import dbus

        self.dbus = dbus
        self.bus = dbus.bus.BusConnection(address)
        self.mock = dbus.Interface(self.bus.get_object("org.bluez", "/"), "org.bluez.Mock")

    def add_hc05(self, address: str = HC05, name: str = "HC-05", pin: str = "1234") -> str:
        """An unpaired module in range; its object path."""
        return str(self.mock.AddHC05("hci0", address, name, pin))

    def add_other(self, address: str, name: str) -> str:
        """Some other device in range (a phone)."""
        return str(self.mock.AddDevice("hci0", address, name))

    def device(self, address: str = HC05) -> dict:
        """The Device1 properties of a module."""
        path = "/org/bluez/hci0/dev_" + address.replace(":", "_")
        props = self.dbus.Interface(self.bus.get_object("org.bluez", path),
                                    "org.freedesktop.DBus.Properties")
        return {str(k): v for k, v in props.GetAll("org.bluez.Device1").items()}

    def __getattr__(self, name):
        return getattr(self.mock, name)


@pytest.fixture
def bluez(system_bus, tmp_path):
    """BlueZ (mocked by python-dbusmock) on the private system bus, adapter hci0 powered."""
    log = open(tmp_path / "dbusmock.log", "w")
    mock = subprocess.Popen(
        [sys.executable, "-m", "dbusmock", "--system", "--template", str(TEMPLATE)],
        stdout=log, stderr=subprocess.STDOUT, env=os.environ.copy())

    import dbus

    def up():
        if mock.poll() is not None:
            pytest.fail(f"dbusmock exited: {(tmp_path / 'dbusmock.log').read_text()[-2000:]}")
        try:
            control = BlueZMock(system_bus)
            control.bus.get_object("org.bluez", "/").Introspect(
                dbus_interface="org.freedesktop.DBus.Introspectable")
            return control
        except dbus.exceptions.DBusException as exc:
            if exc.get_dbus_name() in ("org.freedesktop.DBus.Error.ServiceUnknown",
                                       "org.freedesktop.DBus.Error.NameHasNoOwner"):
                return None  # not up yet
            raise

    control = wait_until(up, timeout=30.0, what="dbusmock's BlueZ on the private bus")
    control.AddAdapter("hci0", "tuktuk-laptop")
    yield control
    mock.terminate()
    mock.wait(5)
    log.close()
