"""``tuktuk hc05 setup`` against a simulated HC-05 answering AT commands on a real pty."""

from __future__ import annotations

import pytest

from tuktuk_tui.cli import main
from tuktuk_tui.device.hc05 import AtError, AtPort, parse_error, setup
from tuktuk_tui.sim.hc05 import DIALECTS, AtResponder, SimulatedHC05


@pytest.fixture(params=DIALECTS)
def module(request):
    """A factory-fresh HC-05 of each firmware dialect, in AT mode on a pty."""
    hc05 = SimulatedHC05(request.param)
    with AtResponder(hc05) as responder:
        yield hc05, responder.port


def test_setup_sets_and_verifies_each_value_in_the_dialects_syntax(module, capsys):
    hc05, port = module
    rc = main(["hc05", "setup", "--port", port, "--name", "TUKTUK-1", "--pin", "4321"])
    out = capsys.readouterr().out
    assert rc == 0, out
    assert (hc05.uart, hc05.name, hc05.pin) == ("115200,0,0", "TUKTUK-1", "4321")
    expected_pin = 'AT+PSWD="4321"' if hc05.version.startswith("3.") else "AT+PSWD=4321"
    writes = [c for c in hc05.commands if c.startswith("AT+PSWD=")]
    assert writes == [expected_pin]
    # each setting queried back after it was written
    assert hc05.commands[-3:] == ["AT+UART?", "AT+NAME?", "AT+PSWD?"]
    assert f"HC-05 firmware {hc05.version}" in out
    assert "uart: 9600,0,0 -> 115200,0,0 (verified)" in out
    assert "name: HC-05 -> TUKTUK-1 (verified)" in out
    assert "pin: 1234 -> 4321 (verified)" in out


def test_second_run_changes_nothing_and_writes_nothing(module, capsys):
    hc05, port = module
    assert main(["hc05", "setup", "--port", port, "--pin", "1234"]) == 0
    capsys.readouterr()
    hc05.commands.clear()
    assert main(["hc05", "setup", "--port", port, "--pin", "1234"]) == 0
    assert "nothing to change" in capsys.readouterr().out
    assert not [c for c in hc05.commands if "=" in c]


def test_old_firmware_pin_stored_with_quotes_is_rewritten():
    # a 3.0-style command sent to 2.0 firmware stores the quotes: the read-back catches it
    hc05 = SimulatedHC05("2.0-20100601", pin='"1234"')
    with AtResponder(hc05) as responder:
        report = setup(responder.port, pin="1234")
    assert hc05.pin == "1234"
    assert report.before["pin"] == '"1234"' and "pin" in report.changed


def test_module_not_in_at_mode_says_how_to_enter_it(capsys):
    with AtResponder(SimulatedHC05(), mode="data") as responder:
        rc = main(["hc05", "setup", "--port", responder.port, "--timeout", "0.3"])
    err = capsys.readouterr().err.strip()
    assert rc == 2
    assert len(err.splitlines()) == 1
    assert "not in AT mode" in err and "KEY/EN" in err and "38400" in err


@pytest.mark.parametrize("argv, words", [
    (["--pin", "12"], "4-16 digits"),
    (["--name", "x" * 33], "1-32 letters"),
    (["--baud", "12345"], "needs 115200"),
])
def test_bad_values_are_refused_before_the_port_is_touched(argv, words, capsys):
    hc05 = SimulatedHC05()
    with AtResponder(hc05) as responder:
        rc = main(["hc05", "setup", "--port", responder.port, *argv])
    err = capsys.readouterr().err
    assert rc == 2 and words in err and "Traceback" not in err
    assert hc05.commands == []


@pytest.mark.parametrize("version", DIALECTS)
def test_error_answers_are_named(version):
    with AtResponder(SimulatedHC05(version)) as responder, AtPort(responder.port) as at:
        at.wake()
        with pytest.raises(AtError, match=r"ERROR:\(0\) command not understood"):
            at.command("AT+BOGUS")
        with pytest.raises(AtError, match=r"ERROR:\(3\) name too long"):
            at.command("AT+NAME=" + "n" * 40)
        assert at.query("AT+VERSION?", "+VERSION:") == version


def test_parse_error_keeps_unknown_codes():
    assert parse_error("ERROR:(1D)") == "ERROR:(1D)"
    assert parse_error("ERROR:(10)") == "ERROR:(10) PIN empty"


def test_missing_port_is_one_line(capsys, tmp_path):
    rc = main(["hc05", "setup", "--port", str(tmp_path / "ttyUSB9")])
    err = capsys.readouterr().err
    assert rc == 2 and "cannot open" in err and len(err.strip().splitlines()) == 1


@pytest.mark.parametrize("behaves_like", DIALECTS)
def test_unknown_firmware_gets_both_pin_syntaxes_and_the_read_back_decides(behaves_like):
    hc05 = SimulatedHC05(behaves_like, reports="4.0-20190815")
    with AtResponder(hc05) as responder:
        report = setup(responder.port, pin="4321")
    assert report.version == "4.0-20190815"
    assert hc05.pin == "4321" and report.after["pin"] == "4321"
    writes = [c for c in hc05.commands if c.startswith("AT+PSWD=")]
    # the 2.0 syntax first; the quoted one only when the first was refused
    assert writes == (["AT+PSWD=4321"] if behaves_like.startswith("2.")
                      else ["AT+PSWD=4321", 'AT+PSWD="4321"'])

