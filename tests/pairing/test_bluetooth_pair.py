"""``tuktuk pair`` and :mod:`tuktuk_tui.device.bluetooth` against BlueZ on a real private D-Bus."""

from __future__ import annotations

import asyncio

import pytest

from tuktuk_tui.cli import main
from tuktuk_tui.device.bluetooth import BlueZ, BluetoothError, parse_bt_url

HC05 = "98:D3:31:F5:12:34"  # the module address conftest's BlueZMock adds by default


def _one_line_exit_2(capsys, rc):
    err = capsys.readouterr().err.strip()
    assert rc == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err
    return err


def test_pair_scans_marks_pairs_and_trusts(bluez, capsys):
    bluez.add_other("11:22:33:44:55:66", "Pixel 7")
    bluez.add_hc05(pin="1234")
    rc = main(["pair", "--scan", "0.5", "--no-connect"])
    out = capsys.readouterr().out
    assert rc == 0, out
    lines = out.splitlines()
    # the module listed first and marked, the phone after it, unmarked
    assert lines[0].startswith("HC-05 ") and HC05 in lines[0]
    assert "Pixel 7" in lines[1] and not lines[1].startswith("HC-05")
    assert f"paired and trusted HC-05 {HC05}" in out
    assert f"tuktuk record --port bt://{HC05}" in out
    props = bluez.device()
    assert props["Paired"] and props["Trusted"]


def test_wrong_pin_is_one_line(bluez, capsys):
    bluez.add_hc05(pin="1234")
    err = _one_line_exit_2(capsys, main(["pair", "--scan", "0.3", "--pin", "0000"]))
    assert "wrong PIN 0000" in err and "--pin" in err
    assert not bluez.device()["Paired"]


def test_module_gone_is_one_line(bluez, capsys):
    bluez.add_hc05()
    bluez.SetGone(HC05, True)
    err = _one_line_exit_2(capsys, main(["pair", "--scan", "0.3", "--address", HC05]))
    assert "did not answer" in err and "Page Timeout" in err and "power the module" in err


def test_module_not_found_is_one_line(bluez, capsys):
    bluez.add_other("11:22:33:44:55:66", "Pixel 7")
    err = _one_line_exit_2(capsys, main(["pair", "--scan", "0.3"]))
    assert "no HC-05 found" in err and "--scan 20" in err


def test_adapter_off_is_one_line(bluez, capsys):
    bluez.add_hc05()
    bluez.SetPowered("hci0", False)
    err = _one_line_exit_2(capsys, main(["pair", "--scan", "0.3"]))
    assert "adapter hci0 is off" in err and "power on" in err


def test_no_bluez_is_one_line(system_bus, capsys):
    err = _one_line_exit_2(capsys, main(["pair", "--scan", "0.3"]))
    assert "BlueZ is not running" in err and "systemctl start bluetooth" in err


def test_no_system_bus_is_one_line(monkeypatch, tmp_path, capsys):
    monkeypatch.setenv("DBUS_SYSTEM_BUS_ADDRESS", f"unix:path={tmp_path / 'nobus'}")
    err = _one_line_exit_2(capsys, main(["pair", "--scan", "0.3"]))
    assert "no D-Bus system bus" in err and "tuktuk ports" in err


def test_several_modules_need_an_address(bluez, capsys):
    bluez.add_hc05()
    bluez.add_hc05("98:D3:31:F5:00:01", "TUKTUK-2")
    err = _one_line_exit_2(capsys, main(["pair", "--scan", "0.3"]))
    assert "several HC-05" in err and "--address" in err


def test_already_paired_module_is_trusted_without_asking_again(bluez):
    bluez.add_hc05(pin="1234")

    async def twice():
        bz = await BlueZ.connect()
        try:
            await bz.adapter()
            device = await bz.find(HC05)
            await bz.pair(device, "1234")
            again = await bz.find(HC05)
            assert again.paired and again.trusted
            await bz.pair(again, "9999")  # no PIN asked: already paired
        finally:
            await bz.close()

    asyncio.run(twice())


@pytest.mark.parametrize("url", ["bt://98:D3:31:F5:12", "bt://98:D3:31:F5:12:34/31", "bt:/x"])
def test_bad_bt_urls_say_how_to_write_one(url):
    with pytest.raises(Exception, match="bt://98:D3:31:F5:12:34"):
        parse_bt_url(url)


def test_bluetooth_error_is_an_input_error():
    from tuktuk_tui.errors import InputError

    assert issubclass(BluetoothError, InputError)


def test_pin_is_asked_on_a_terminal(bluez):
    """Without --pin, 'tuktuk pair' asks on a real terminal (a pty), 1234 offered."""
    import os
    import pty
    import select
    import subprocess
    import sys
    import time

    bluez.add_hc05(pin="4321")
    master, slave = pty.openpty()
    proc = subprocess.Popen([sys.executable, "-m", "tuktuk_tui", "pair", "--scan", "0.3",
                             "--no-connect"], stdin=slave, stdout=slave, stderr=slave,
                            env=os.environ.copy())
    os.close(slave)
    out = b""
    answered = False
    deadline = time.monotonic() + 60
    while time.monotonic() < deadline:
        ready, _, _ = select.select([master], [], [], 0.5)
        if not ready:
            if proc.poll() is not None:
                break
            continue
        try:
            chunk = os.read(master, 1024)
        except OSError:  # the child closed the terminal
            break
        out += chunk
        if not answered and b"PIN of the module [1234]: " in out:
            os.write(master, b"4321\r")
            answered = True
    os.close(master)
    assert proc.wait(30) == 0, out.decode(errors="replace")
    assert answered and b"paired and trusted HC-05 98:D3:31:F5:12:34" in out
    assert bluez.device()["Paired"]
