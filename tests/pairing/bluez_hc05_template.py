"""python-dbusmock template: BlueZ 5 (dbusmock's bluez5 template) with HC-05 modules added.

The stock template pairs without asking anybody and has no serial profile. This one adds
what BlueZ does with an HC-05:

* ``Device1.Pair`` asks the registered default agent ``RequestPinCode`` and fails with
  ``org.bluez.Error.AuthenticationFailed`` when the answer is not the module's PIN;
* ``ProfileManager1.RegisterProfile`` remembers who registered which profile;
* ``Device1.ConnectProfile`` makes a socket pair, bridges one end to the module's serial
  side (a pty of ``tuktuk simulate``) and hands the other end to the profile's
  ``NewConnection`` by fd passing, as BlueZ does with the RFCOMM socket;
* a module that is ``gone`` answers Pair and ConnectProfile with
  ``org.bluez.Error.ConnectionAttemptFailed: Page Timeout``.

Mock-only methods on ``/`` (interface ``org.bluez.Mock``): ``AddHC05(adapter, address, name,
pin)``, ``SetSerialPeer(address, path)``, ``SetGone(address, gone)``, ``SetPowered(adapter,
on)``.
"""

import os
import select
import socket
import threading
import tty

import dbus
import dbus.service
from dbusmock import mockobject
from dbusmock.templates.bluez5 import *  # noqa: F401,F403 - the template's methods on '/'
from dbusmock.templates.bluez5 import load as bluez5_load

DEVICE_IFACE = "org.bluez.Device1"
ADAPTER_IFACE = "org.bluez.Adapter1"
AGENT_MANAGER_IFACE = "org.bluez.AgentManager1"
PROFILE_MANAGER_IFACE = "org.bluez.ProfileManager1"
MOCK_IFACE = "org.bluez.Mock"

# who registered what: agent path -> bus name; profile uuid -> (bus name, path)
AGENTS = {}
PROFILES = {}
DEFAULT_AGENT = []


def _device(address):
    for path, obj in mockobject.objects.items():
        props = obj.props.get(DEVICE_IFACE)
        if props and str(props["Address"]).upper() == address.upper():
            return path, obj
    raise dbus.exceptions.DBusException(f"no device {address}", name=MOCK_IFACE + ".NoSuchDevice")


@dbus.service.method(AGENT_MANAGER_IFACE, in_signature="os", out_signature="",
                     sender_keyword="sender")
def _register_agent(manager, agent_path, capability, sender=None):
    AGENTS[str(agent_path)] = sender


@dbus.service.method(AGENT_MANAGER_IFACE, in_signature="o", out_signature="",
                     sender_keyword="sender")
def _request_default_agent(manager, agent_path, sender=None):
    if str(agent_path) not in AGENTS:
        raise dbus.exceptions.DBusException("Agent not registered",
                                            name="org.bluez.Error.DoesNotExist")
    DEFAULT_AGENT[:] = [str(agent_path)]


@dbus.service.method(AGENT_MANAGER_IFACE, in_signature="o", out_signature="")
def _unregister_agent(manager, agent_path):
    AGENTS.pop(str(agent_path), None)
    if DEFAULT_AGENT == [str(agent_path)]:
        DEFAULT_AGENT.clear()


@dbus.service.method(PROFILE_MANAGER_IFACE, in_signature="osa{sv}", out_signature="",
                     sender_keyword="sender")
def _register_profile(manager, profile_path, uuid, options, sender=None):
    PROFILES[str(uuid).lower()] = (sender, str(profile_path))


def _set_device(device, **props):
    for key, value in props.items():
        device.props[DEVICE_IFACE][key] = dbus.Boolean(value, variant_level=1)
    device.EmitSignal(dbus.PROPERTIES_IFACE, "PropertiesChanged", "sa{sv}as", [
        DEVICE_IFACE, {k: dbus.Boolean(v, variant_level=1) for k, v in props.items()}, []])


def _gone_error():
    return dbus.exceptions.DBusException("Page Timeout",
                                         name="org.bluez.Error.ConnectionAttemptFailed")


@dbus.service.method(DEVICE_IFACE, in_signature="", out_signature="",
                     async_callbacks=("ok", "fail"))
def _pair(device, ok=None, fail=None):
    if device.gone:
        fail(_gone_error())
        return
    if device.props[DEVICE_IFACE]["Paired"]:
        fail(dbus.exceptions.DBusException("Already Exists", name="org.bluez.Error.AlreadyExists"))
        return
    if not DEFAULT_AGENT:
        fail(dbus.exceptions.DBusException("no agent", name="org.bluez.Error.AuthenticationFailed"))
        return
    agent = dbus.Interface(
        device.connection.get_object(AGENTS[DEFAULT_AGENT[0]], DEFAULT_AGENT[0]),
        "org.bluez.Agent1")

    def answered(pin):
        if str(pin) != device.pin:
            fail(dbus.exceptions.DBusException("Authentication Failed",
                                               name="org.bluez.Error.AuthenticationFailed"))
            return
        _set_device(device, Paired=True)
        ok()

    agent.RequestPinCode(dbus.ObjectPath(device.path), reply_handler=answered,
                         error_handler=lambda e: fail(dbus.exceptions.DBusException(
                             str(e), name="org.bluez.Error.AuthenticationCanceled")))


def _bridge(sock, fd):
    """Copy bytes both ways between the socket and the serial peer (a pty) until either ends."""
    try:
        while True:
            ready, _, _ = select.select([sock, fd], [], [], 0.5)
            if sock in ready:
                data = sock.recv(4096)
                if not data:
                    return
                os.write(fd, data)
            if fd in ready:
                data = os.read(fd, 4096)
                if not data:
                    return
                sock.sendall(data)
    except OSError:
        return
    finally:
        os.close(fd)
        sock.close()


@dbus.service.method(DEVICE_IFACE, in_signature="s", out_signature="",
                     async_callbacks=("ok", "fail"))
def _connect_profile(device, uuid, ok=None, fail=None):
    if device.gone:
        fail(_gone_error())
        return
    if str(uuid).lower() not in PROFILES or device.serial_peer is None:
        fail(dbus.exceptions.DBusException("Protocol not available",
                                           name="org.bluez.Error.NotAvailable"))
        return
    owner, profile_path = PROFILES[str(uuid).lower()]
    try:  # the module's side of the radio: absent while its pty is away (a link loss)
        fd = os.open(device.serial_peer, os.O_RDWR | os.O_NOCTTY)
    except OSError:
        fail(_gone_error())
        return
    tty.setraw(fd)
    ours, theirs = socket.socketpair()
    threading.Thread(target=_bridge, args=(ours, fd), daemon=True).start()
    profile = dbus.Interface(device.connection.get_object(owner, profile_path),
                             "org.bluez.Profile1")

    def handed():
        theirs.close()
        _set_device(device, Connected=True)
        ok()

    profile.NewConnection(dbus.ObjectPath(device.path), dbus.types.UnixFd(theirs.fileno()),
                          dbus.Dictionary({}, signature="sv"), reply_handler=handed,
                          error_handler=lambda e: fail(dbus.exceptions.DBusException(
                              str(e), name="org.bluez.Error.Failed")))


@dbus.service.method(MOCK_IFACE, in_signature="ssss", out_signature="s")
def AddHC05(self, adapter, address, name, pin):
    """An unpaired HC-05 with this PIN, found by a scan."""
    path = AddDevice(self, adapter, address, name)  # noqa: F405 - from bluez5
    device = mockobject.objects[path]
    device.pin = str(pin)
    device.gone = False
    device.serial_peer = None
    device.methods[DEVICE_IFACE]["Pair"] = ("", "", None, _pair)
    device.methods[DEVICE_IFACE]["ConnectProfile"] = ("s", "", None, _connect_profile)
    return path


@dbus.service.method(MOCK_IFACE, in_signature="ss", out_signature="")
def SetSerialPeer(self, address, path):
    """Where the module's serial side is: ConnectProfile bridges the socket to it."""
    _device(address)[1].serial_peer = str(path)


@dbus.service.method(MOCK_IFACE, in_signature="sb", out_signature="")
def SetGone(self, address, gone):
    """The module is switched off or out of range (or back)."""
    _device(address)[1].gone = bool(gone)


@dbus.service.method(MOCK_IFACE, in_signature="sb", out_signature="")
def SetPowered(self, adapter, on):
    """Switch the adapter on or off."""
    obj = mockobject.objects["/org/bluez/" + adapter]
    obj.props[ADAPTER_IFACE]["Powered"] = dbus.Boolean(on, variant_level=1)


def load(mock, parameters):
    """The bluez5 template, then our agent and profile managers."""
    bluez5_load(mock, parameters)
    manager = mockobject.objects["/org/bluez"]
    manager.methods[AGENT_MANAGER_IFACE]["RegisterAgent"] = ("os", "", None, _register_agent)
    manager.methods[AGENT_MANAGER_IFACE]["RequestDefaultAgent"] = (
        "o", "", None, _request_default_agent)
    manager.methods[AGENT_MANAGER_IFACE]["UnregisterAgent"] = ("o", "", None, _unregister_agent)
    manager.methods[PROFILE_MANAGER_IFACE]["RegisterProfile"] = (
        "osa{sv}", "", None, _register_profile)
