"""Pair with the HC-05 through BlueZ's D-Bus API; open its serial port profile without ``rfcomm``.

Linux only: BlueZ 5 (``bluetoothd``) on the system bus, spoken to with the asyncio client
``dbus-fast`` so that the app's Textual loop runs it directly. The steps are BlueZ's own
(``doc/org.bluez.Adapter``, ``Device``, ``Agent``, ``Profile``):

1. find the adapter (``org.bluez.Adapter1``), refuse when it is off;
2. scan (``StartDiscovery``) and list the devices, HC-05/HC-06 by name first;
3. pair (``Device1.Pair``) with a PIN agent (``Agent1.RequestPinCode``: legacy pairing, which
   is what the HC-05 does; PIN 1234 from the factory), then set ``Trusted``;
4. open the serial port profile (SPP, UUID 0x1101): register an ``org.bluez.Profile1`` client
   and call ``Device1.ConnectProfile``; BlueZ connects RFCOMM and hands the socket over in
   ``NewConnection`` (fd passing). No ``rfcomm bind``, no root.

Every failure is a :class:`BluetoothError` (an :class:`InputError`: one line, exit code 2)
saying what to do: no system bus, no BlueZ, no adapter, adapter off, module not found,
wrong PIN, module gone.

Examples
--------
>>> parse_bt_url("bt://98:d3:31:f5:12:34/2")
('98:D3:31:F5:12:34', 2)
>>> is_hc05_name("HC-05") and is_hc05_name("TUKTUK-1") and not is_hc05_name("Pixel 7")
True
"""

# No "from __future__ import annotations": dbus-fast reads the D-Bus signatures of the
# service methods below from their annotations at class creation.

import asyncio
import os
import re
import socket
from dataclasses import dataclass
from typing import Optional

from tuktuk_tui.errors import InputError

__all__ = [
    "SPP_UUID",
    "BluetoothError",
    "BtDevice",
    "BlueZ",
    "parse_bt_url",
    "is_hc05_name",
]

#: Serial Port Profile, the one the HC-05 offers (Bluetooth assigned number 0x1101).
SPP_UUID = "00001101-0000-1000-8000-00805f9b34fb"
BLUEZ = "org.bluez"
_OM = "org.freedesktop.DBus.ObjectManager"
_PROPS = "org.freedesktop.DBus.Properties"
_ADAPTER = "org.bluez.Adapter1"
_DEVICE = "org.bluez.Device1"
_AGENT_PATH = "/org/tuktuk/agent"
_PROFILE_PATH = "/org/tuktuk/spp"

_MAC_RE = re.compile(r"(?:[0-9A-Fa-f]{2}:){5}[0-9A-Fa-f]{2}")
_URL_RE = re.compile(r"bt://((?:[0-9A-Fa-f]{2}:){5}[0-9A-Fa-f]{2})(?:/(\d{1,2}))?/?")
#: Names the tuktuk modules carry from the factory or after 'tuktuk hc05 setup'.
_HC05_NAME = re.compile(r"hc-?0[56]|tuktuk|linvor", re.I)

_NEAR = ("power the module (its LED blinks fast when it can be found), bring it within a few "
         "metres")


class BluetoothError(InputError):
    """Pairing or connecting failed; the message says what to do."""


def parse_bt_url(url: str) -> tuple[str, Optional[int]]:
    """``bt://MAC[/channel]`` -> ``(MAC upper-case, channel or None)``; InputError otherwise."""
    m = _URL_RE.fullmatch(url.strip())
    if not m:
        raise InputError(f"{url!r}: write a Bluetooth link as bt://98:D3:31:F5:12:34 or "
                         "bt://98:D3:31:F5:12:34/1 (channel 1-30)")
    channel = int(m.group(2)) if m.group(2) else None
    if channel is not None and not 1 <= channel <= 30:
        raise InputError(f"{url!r}: RFCOMM channels are 1-30 (the HC-05 uses 1)")
    return m.group(1).upper(), channel


def is_hc05_name(name: str) -> bool:
    """Whether a Bluetooth name looks like an HC-05/HC-06 (factory or tuktuk-named)."""
    return bool(_HC05_NAME.search(name or ""))


@dataclass(frozen=True)
class BtDevice:
    """One device BlueZ knows, as the pair list shows it."""

    address: str
    name: str
    path: str
    paired: bool
    trusted: bool
    rssi: Optional[int]

    @property
    def hc05(self) -> bool:
        """Named like an HC-05/HC-06 module."""
        return is_hc05_name(self.name)

    @property
    def named(self) -> bool:
        """BlueZ has a name for it (else only its address is known)."""
        return bool(self.name) and self.name.replace("-", ":").upper() != self.address

    @property
    def url(self) -> str:
        """The link URL that opens it: ``bt://MAC``."""
        return f"bt://{self.address}"

    def label(self) -> str:
        """``HC-05  98:D3:…  (paired)`` for a list."""
        flags = [f for f, on in (("paired", self.paired), ("trusted", self.trusted)) if on]
        mark = "HC-05 " if self.hc05 else "      "
        return f"{mark}{self.address}  {self.name or '(no name)'}" + (
            f"  ({', '.join(flags)})" if flags else "")


_CONTROL = re.compile(r"[\x00-\x1f\x7f-\x9f]")


def _clean(text: str) -> str:
    """A device's text (its name, an error) without control characters, for the terminal."""
    return _CONTROL.sub("", str(text))


def _error_text(error_name: str, text: str) -> str:
    return f"{error_name}: {text}" if text else error_name


def _dbus_services():
    """dbus-fast's classes, imported when used (the CLI's --help must not pay for them)."""
    try:
        from dbus_fast import BusType, Message, MessageType, Variant
        from dbus_fast.aio import MessageBus
        from dbus_fast.service import ServiceInterface, method
    except ImportError as exc:  # pragma: no cover - dbus-fast is a dependency
        raise BluetoothError(f"dbus-fast is missing ({exc}): pip install dbus-fast") from exc
    return BusType, Message, MessageType, Variant, MessageBus, ServiceInterface, method


def _make_agent(pin: str):
    """An ``org.bluez.Agent1`` that answers PIN requests with ``pin`` (legacy pairing)."""
    *_, ServiceInterface, method = _dbus_services()

    class PinAgent(ServiceInterface):
        def __init__(self):
            super().__init__("org.bluez.Agent1")
            self.pin = pin
            self.asked = 0

        @method()
        def RequestPinCode(self, device: "o") -> "s":  # noqa: F821 - D-Bus signature
            """BlueZ asks the PIN for legacy pairing: the one given."""
            self.asked += 1
            return self.pin

        @method()
        def RequestPasskey(self, device: "o") -> "u":  # noqa: F821
            """Secure simple pairing asks a number: the PIN read as one."""
            self.asked += 1
            return int(self.pin) if self.pin.isdigit() else 0

        @method()
        def RequestConfirmation(self, device: "o", passkey: "u"):  # noqa: F821
            """Confirm a passkey (we paired on purpose)."""
            return None

        @method()
        def AuthorizeService(self, device: "o", uuid: "s"):  # noqa: F821
            """Allow the service (the module we pair with)."""
            return None

        @method()
        def Release(self):
            """BlueZ no longer uses the agent."""
            return None

        @method()
        def Cancel(self):
            """BlueZ gave up a request."""
            return None

    return PinAgent()


def _make_profile(connections: "asyncio.Queue"):
    """An ``org.bluez.Profile1`` client whose ``NewConnection`` puts ``(device, fd)`` on a queue."""
    *_, ServiceInterface, method = _dbus_services()

    class SerialProfile(ServiceInterface):
        def __init__(self):
            super().__init__("org.bluez.Profile1")

        @method()
        def NewConnection(self, device: "o", fd: "h", fd_properties: "a{sv}"):  # noqa: F821
            """BlueZ hands the connected RFCOMM socket over (dbus-fast: an fd we own)."""
            connections.put_nowait((device, os.dup(fd)))
            os.close(fd)

        @method()
        def RequestDisconnection(self, device: "o"):  # noqa: F821
            """BlueZ will disconnect: the link notices the closed socket itself."""
            return None

        @method()
        def Release(self):
            """BlueZ no longer uses the profile."""
            return None

    return SerialProfile()


class BlueZ:
    """A connection to BlueZ on the system bus (``DBUS_SYSTEM_BUS_ADDRESS`` is honoured).

    Use :meth:`connect`, then :meth:`adapter`, :meth:`scan`, :meth:`pair`, :meth:`open_serial`;
    :meth:`close` at the end (it also ends an open serial connection's profile).
    """

    def __init__(self, bus, adapter_path: Optional[str] = None) -> None:
        self.bus = bus
        self.adapter_path = adapter_path
        self._profile_registered = False

    @classmethod
    async def connect(cls) -> "BlueZ":
        """Connect to the system bus and check that BlueZ answers."""
        BusType, *_, MessageBus, _, _ = _dbus_services()
        address = os.environ.get("DBUS_SYSTEM_BUS_ADDRESS",
                                 "unix:path=/var/run/dbus/system_bus_socket")
        try:
            bus = await MessageBus(bus_type=BusType.SYSTEM, negotiate_unix_fd=True).connect()
        except (OSError, ValueError, EOFError) as exc:
            raise BluetoothError(
                f"no D-Bus system bus at {address} ({exc}): pairing from the app needs Linux "
                "with BlueZ; on macOS or Windows pair the HC-05 in the system settings and pick "
                "its port in 'tuktuk ports'") from exc
        self = cls(bus)
        try:
            await self._call("/", _OM, "GetManagedObjects")
        except BaseException:
            bus.disconnect()
            raise
        return self

    async def close(self) -> None:
        """Leave the bus (BlueZ then drops our agent and profile)."""
        self.bus.disconnect()

    async def _call(self, path: str, interface: str, member: str, signature: str = "",
                    body: tuple = ()):
        _, Message, MessageType, *_ = _dbus_services()
        reply = await self.bus.call(Message(destination=BLUEZ, path=path, interface=interface,
                                            member=member, signature=signature, body=list(body)))
        if reply.message_type == MessageType.ERROR:
            name = reply.error_name or "error"
            text = str(reply.body[0]) if reply.body else ""
            if name in ("org.freedesktop.DBus.Error.ServiceUnknown",
                        "org.freedesktop.DBus.Error.NameHasNoOwner"):
                raise BluetoothError("BlueZ is not running (nobody owns org.bluez on the system "
                                     "bus): start it with 'sudo systemctl start bluetooth'")
            raise _DBusCallError(name, text)
        return reply.body

    async def objects(self) -> dict:
        """BlueZ's objects: path -> interface -> property -> value (variants unwrapped)."""
        (managed,) = await self._call("/", _OM, "GetManagedObjects")
        return {path: {iface: {k: getattr(v, "value", v) for k, v in props.items()}
                       for iface, props in ifaces.items()}
                for path, ifaces in managed.items()}

    async def adapter(self, name: Optional[str] = None) -> str:
        """The adapter's object path (``hci0`` or the first); refuses a missing or an off one."""
        objects = await self.objects()
        adapters = sorted(p for p, i in objects.items() if _ADAPTER in i)
        if name:
            adapters = [p for p in adapters if p.rsplit("/", 1)[-1] == name]
        if not adapters:
            which = f"adapter {name}" if name else "Bluetooth adapter"
            raise BluetoothError(f"BlueZ has no {which}: plug in a Bluetooth dongle or switch "
                                 "Bluetooth on in the system settings ('rfkill unblock bluetooth')")
        path = adapters[0]
        if not objects[path][_ADAPTER].get("Powered", False):
            hci = path.rsplit("/", 1)[-1]
            raise BluetoothError(f"the Bluetooth adapter {hci} is off: switch it on "
                                 "('bluetoothctl power on', or 'rfkill unblock bluetooth'), "
                                 "then pair again")
        self.adapter_path = path
        return path

    async def devices(self) -> list[BtDevice]:
        """Devices under the adapter: HC-05-like first, then named ones, then by signal."""
        objects = await self.objects()
        found = []
        for path, ifaces in objects.items():
            props = ifaces.get(_DEVICE)
            if props is None or (self.adapter_path and props.get("Adapter") != self.adapter_path):
                continue
            found.append(BtDevice(str(props.get("Address", "")).upper(),
                                  _clean(props.get("Alias") or props.get("Name") or ""), path,
                                  bool(props.get("Paired")), bool(props.get("Trusted")),
                                  props.get("RSSI")))
        return sorted(found, key=lambda d: (not d.hc05, not d.named, -(d.rssi or -200),
                                            d.address))

    async def scan(self, seconds: float, *, address: Optional[str] = None,
                   on_devices=None) -> list[BtDevice]:
        """Discover for ``seconds`` (sooner when ``address`` shows up); the devices found.

        ``on_devices`` (optional) is called with the list so far about every 0.2 s, for a
        screen that fills its table while the scan runs.
        """
        _, _, _, Variant, *_ = _dbus_services()
        path = self.adapter_path or await self.adapter()
        # The HC-05 is Bluetooth classic only: BR/EDR inquiry, no LE scan in between
        await self._call(path, _ADAPTER, "SetDiscoveryFilter", "a{sv}",
                         ({"Transport": Variant("s", "bredr")},))
        await self._call(path, _ADAPTER, "StartDiscovery")
        try:
            loop = asyncio.get_running_loop()
            deadline = loop.time() + seconds
            while loop.time() < deadline:
                devices = await self.devices()
                if on_devices is not None:
                    on_devices(devices)
                if address and any(d.address == address for d in devices):
                    break
                await asyncio.sleep(min(0.2, max(0.0, deadline - loop.time())))
        finally:
            try:
                await self._call(path, _ADAPTER, "StopDiscovery")
            except _DBusCallError:  # discovery may already have stopped (adapter reset)
                pass
        return await self.devices()

    async def find(self, address: str) -> BtDevice:
        """The device with ``address`` among those BlueZ knows; BluetoothError when absent."""
        for device in await self.devices():
            if device.address == address.upper():
                return device
        raise BluetoothError(f"{address} is not among the devices BlueZ has seen: {_NEAR}, "
                             "then 'tuktuk pair' (it scans)")

    async def pair(self, device: BtDevice, pin: str) -> None:
        """Pair with ``pin`` through our agent (skipped when already paired), then trust."""
        _, _, _, Variant, *_ = _dbus_services()
        if not device.paired:
            agent = _make_agent(pin)
            self.bus.export(_AGENT_PATH, agent)
            try:
                await self._call("/org/bluez", "org.bluez.AgentManager1", "RegisterAgent", "os",
                                 (_AGENT_PATH, "KeyboardOnly"))
                await self._call("/org/bluez", "org.bluez.AgentManager1", "RequestDefaultAgent",
                                 "o", (_AGENT_PATH,))
                await self._call(device.path, _DEVICE, "Pair")
            except _DBusCallError as exc:
                raise _pair_error(exc, device, pin) from exc
            finally:
                try:
                    await self._call("/org/bluez", "org.bluez.AgentManager1", "UnregisterAgent",
                                     "o", (_AGENT_PATH,))
                except _DBusCallError:  # BlueZ released it already
                    pass
                self.bus.unexport(_AGENT_PATH)
        try:
            await self._call(device.path, _PROPS, "Set", "ssv",
                             (_DEVICE, "Trusted", Variant("b", True)))
        except _DBusCallError as exc:
            raise _pair_error(exc, device, pin) from exc

    async def open_serial(self, device: BtDevice, timeout_s: float = 10.0) -> socket.socket:
        """The HC-05's serial port profile as a connected stream socket (Profile1 fd passing).

        The bus connection must stay open while the socket is used: BlueZ shuts the RFCOMM
        link down when the profile's owner leaves.
        """
        _, _, _, Variant, *_ = _dbus_services()
        connections: asyncio.Queue = asyncio.Queue()
        if not self._profile_registered:
            self.bus.export(_PROFILE_PATH, _make_profile(connections))
            self._connections = connections
            try:
                await self._call("/org/bluez", "org.bluez.ProfileManager1", "RegisterProfile",
                                 "osa{sv}", (_PROFILE_PATH, SPP_UUID, {
                                     "Name": Variant("s", "tuktuk serial"),
                                     "Role": Variant("s", "client"),
                                     "AutoConnect": Variant("b", False)}))
            except _DBusCallError as exc:
                raise BluetoothError(f"BlueZ refused the serial profile ({exc}): pair by hand "
                                     "and bind a port ('sudo rfcomm bind 0 "
                                     f"{device.address} 1', then /dev/rfcomm0)") from exc
            self._profile_registered = True
        connections = self._connections
        try:
            await self._call(device.path, _DEVICE, "ConnectProfile", "s", (SPP_UUID,))
            _, fd = await asyncio.wait_for(connections.get(), timeout_s)
        except _DBusCallError as exc:
            raise _connect_error(exc, device) from exc
        except asyncio.TimeoutError as exc:
            raise BluetoothError(f"{device.address}: BlueZ connected but handed no serial "
                                 f"socket within {timeout_s:g} s; {_NEAR}") from exc
        return socket.socket(fileno=fd)


class _DBusCallError(Exception):
    """A D-Bus error reply: ``name`` and text."""

    def __init__(self, name: str, text: str) -> None:
        # BlueZ's texts are one line; anything else (a service's traceback) keeps its first
        text = _clean(text.strip().splitlines()[0]) if text.strip() else ""
        super().__init__(_error_text(name, text))
        self.name = name
        self.text = text


def _pair_error(exc: _DBusCallError, device: BtDevice, pin: str) -> BluetoothError:
    who = f"{device.name or 'the module'} {device.address}"
    if exc.name in ("org.bluez.Error.AuthenticationFailed",
                    "org.bluez.Error.AuthenticationRejected",
                    "org.bluez.Error.AuthenticationCanceled"):
        return BluetoothError(f"pairing with {who} failed: wrong PIN {pin} (factory PIN 1234; "
                              "'tuktuk hc05 setup' sets it): give the right one with --pin")
    return _connect_error(exc, device)


def _connect_error(exc: _DBusCallError, device: BtDevice) -> BluetoothError:
    who = f"{device.name or 'the module'} {device.address}"
    if exc.name in ("org.freedesktop.DBus.Error.UnknownObject",
                    "org.freedesktop.DBus.Error.UnknownMethod"):
        return BluetoothError(f"{who} is gone (BlueZ forgot it): {_NEAR}, then pair again")
    if exc.name in ("org.bluez.Error.ConnectionAttemptFailed",
                    "org.bluez.Error.AuthenticationTimeout", "org.bluez.Error.Failed",
                    "org.bluez.Error.NotAvailable", "org.bluez.Error.InProgress"):
        return BluetoothError(f"{who} did not answer ({exc.text or exc.name}): {_NEAR}, "
                              "and check that no other computer is connected to it")
    return BluetoothError(f"{who}: BlueZ said {exc}")
