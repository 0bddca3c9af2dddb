"""Rig check before the first lap: are both sensors mounted, genuine, quiet, and is the link sound?

Pure: a few seconds of samples recorded at rest (arrays in) give a :class:`RigCheck` (frozen)
with one :class:`Finding` per item and a go / no-go verdict. The items and their limits:

``who_am_i``
    WHO_AM_I (register 0x75) reads 0x68 on a genuine MPU-6050, at either address; clones read
    other values (0x98, 0x70, ...). A clone is a warning, never a no-go: it may work, its noise
    and scale are what the next items check.
``gravity``
    At rest each sensor reads 1 g. The mean's magnitude must lie within 1 g ± 10 % (sensitivity
    ±3 %, zero-g offsets up to 80 mg: anything beyond is a wrong range or a broken part). Its
    direction gives the mounting: z must point up (z < 0 is a sensor upside down), and the
    tilt from +z, ``arccos(z / |a|)``, is fine up to 5° (the zero-g offsets alone can make
    3°), a warning up to 15° (the vertical axis reads ``cos(tilt)`` of the vertical motion),
    a no-go beyond.
``noise``
    The r.m.s. about the mean of each axis against the datasheet's noise density
    400 µg/√Hz over the DLPF bandwidth (PS-MPU-6000A 6.2: 3.9 mg at DLPF 94 Hz; sampled
    white noise keeps its variance whatever the sample rate). Above 2x: the rig is not at
    rest (engine running, someone leaning on it) or the part is bad; below 0.1x: the
    sensor is stuck.
``rate``
    The rate the config frame announces against the rate the test plan expects, and the rate
    measured from the device clock (``t_us``) and from the laptop's clock against the
    announced one (1 % and 3 %).
``link``
    Frames lost (sequence gaps) over frames sent: up to 0.1 % is fine, up to 1 % a warning;
    CRC errors; the spread of the delivery delay (laptop arrival minus device time), which
    grows with radio retries. A link that dropped during the check is a no-go.

Examples
--------
>>> import numpy as np
>>> rng = np.random.default_rng(0)
>>> n = 1250
>>> rest = np.column_stack([np.zeros(n), np.zeros(n), np.full(n, 9.80665)])
>>> rest = rest + rng.normal(0, 0.038, (n, 3))
>>> check = check_rig(RigSamples(t=np.arange(n) / 250, seat=rest, diff=rest, seq_span=n,
...                              host_s=(0.0, (n - 1) / 250), rate_hz=250, expected_rate_hz=250,
...                              dlpf_cfg=2, whoami_seat=0x68, whoami_diff=0x68))
>>> check.go
True
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field

import numpy as np

__all__ = [
    "G0",
    "GENUINE_WHOAMI",
    "NOISE_DENSITY_G",
    "DLPF_BANDWIDTH_HZ",
    "Finding",
    "RigSamples",
    "RigCheck",
    "check_rig",
    "datasheet_noise_g",
]

#: Standard gravity (m/s²), ISO 80000-3.
G0 = 9.80665
#: WHO_AM_I of a genuine MPU-6050 (RM-MPU-6000A 4.32), at address 0x68 or 0x69.
GENUINE_WHOAMI = 0x68
#: Accelerometer noise density, PS-MPU-6000A 6.2 (g/√Hz).
NOISE_DENSITY_G = 400e-6
#: Accelerometer bandwidth per DLPF_CFG (register 0x1A), RM-MPU-6000A 4.3.
DLPF_BANDWIDTH_HZ = {0: 260, 1: 184, 2: 94, 3: 44, 4: 21, 5: 10, 6: 5}

OK, WARN, NO_GO = "ok", "warning", "no-go"


@dataclass(frozen=True)
class Finding:
    """One checked item: ``level`` is ok / warning / no-go; ``fix`` says what to do."""

    sensor: str  # "seat", "diff", "device" or "link"
    item: str
    level: str
    value: str
    fix: str = ""

    def line(self) -> str:
        """``seat gravity no-go: z reads -1.00 g (upside down) -> fix``."""
        text = f"{self.sensor} {self.item} {self.level}: {self.value}"
        return f"{text}; fix: {self.fix}" if self.fix and self.level != OK else text


@dataclass(frozen=True)
class RigSamples:
    """What the check looks at (arrays from a few seconds at rest).

    Attributes
    ----------
    t : (n,) float
        Device time of each sample received, s (``micros()``).
    seat, diff : (n, 3) float
        Accelerations, m/s², z up.
    seq_span : int
        Samples the device made over the window (last seq - first seq + 1).
    host_s : (float, float)
        Laptop clock at the first and the last sample's arrival, s.
    arrival_s : (n,) float, optional
        Laptop clock at each sample's arrival (for the delivery delay spread).
    rate_hz, dlpf_cfg, whoami_seat, whoami_diff : int or None
        From the config frame (``None``: none arrived).
    expected_rate_hz : int
        The rate the test plan is set for.
    crc_errors, sensor_missing : int, (int, int)
        Damaged frames; frames flagged with the seat / diff sensor not answering.
    link_drops : int
        Times the link was lost during the check.
    requested_s : float, optional
        Seconds of samples the check asked for (a shorter window is a warning).
    """

    t: np.ndarray
    seat: np.ndarray
    diff: np.ndarray
    seq_span: int
    host_s: tuple[float, float]
    rate_hz: int | None
    expected_rate_hz: int
    dlpf_cfg: int | None
    whoami_seat: int | None
    whoami_diff: int | None
    arrival_s: np.ndarray | None = None
    crc_errors: int = 0
    sensor_missing: tuple[int, int] = (0, 0)
    link_drops: int = 0
    requested_s: float | None = None


@dataclass(frozen=True)
class RigCheck:
    """The verdict: every finding, and whether the rig may go."""

    findings: tuple[Finding, ...]
    samples: int
    seconds: float
    figures: dict = field(default_factory=dict)

    @property
    def go(self) -> bool:
        """No item is a no-go (warnings allowed)."""
        return not any(f.level == NO_GO for f in self.findings)

    @property
    def problems(self) -> tuple[Finding, ...]:
        """The no-go findings, then the warnings."""
        return tuple(sorted((f for f in self.findings if f.level != OK),
                            key=lambda f: f.level != NO_GO))

    def verdict(self) -> str:
        """The one go / no-go line."""
        nogo = [f for f in self.findings if f.level == NO_GO]
        warn = [f for f in self.findings if f.level == WARN]
        if nogo:
            return (f"NO-GO: {len(nogo)} problem(s): "
                    + "; ".join(f"{f.sensor} {f.item}" for f in nogo)
                    + (f" (and {len(warn)} warning(s))" if warn else ""))
        tail = f", {len(warn)} warning(s)" if warn else ""
        return f"GO: rig ready ({self.samples} samples in {self.seconds:.1f} s{tail})"

    def as_dict(self) -> dict:
        """Plain JSON for the session manifest."""
        return {"go": self.go, "verdict": self.verdict(), "samples": self.samples,
                "seconds": round(self.seconds, 3), "figures": self.figures,
                "findings": [asdict(f) for f in self.findings]}


def datasheet_noise_g(dlpf_cfg: int | None) -> float:
    """The r.m.s. noise the datasheet gives at rest, g: density × √(DLPF bandwidth)."""
    bandwidth = DLPF_BANDWIDTH_HZ.get(dlpf_cfg if dlpf_cfg is not None else 2, 94)
    return NOISE_DENSITY_G * float(np.sqrt(bandwidth))


def _who_am_i(sensor: str, value: int | None) -> Finding:
    if value is None:
        return Finding(sensor, "who_am_i", NO_GO, "no config frame received",
                       "flash the tuktuk firmware (it announces rate, range and WHO_AM_I)")
    if value == GENUINE_WHOAMI:
        return Finding(sensor, "who_am_i", OK, f"0x{value:02X} (genuine MPU-6050)")
    return Finding(sensor, "who_am_i", WARN,
                   f"0x{value:02X}, a genuine MPU-6050 reads 0x68: a clone",
                   "it may work: trust its noise and gravity lines below, and calibrate it "
                   "before a paper measurement")


def _gravity(sensor: str, acc: np.ndarray) -> tuple[Finding, dict]:
    mean = acc.mean(axis=0) / G0
    magnitude = float(np.linalg.norm(mean))
    figures = {"mean_g": [round(float(v), 4) for v in mean], "magnitude_g": round(magnitude, 4)}
    if not 0.9 <= magnitude <= 1.1:
        return Finding(sensor, "gravity", NO_GO,
                       f"|a| = {magnitude:.2f} g at rest, not 1 g",
                       "check the range setting and the sensor (it reads a wrong scale)"), figures
    tilt = float(np.degrees(np.arccos(np.clip(mean[2] / magnitude, -1.0, 1.0))))
    figures["tilt_deg"] = round(tilt, 2)
    if mean[2] < 0:
        return Finding(sensor, "gravity", NO_GO,
                       f"z reads {mean[2]:+.2f} g: mounted upside down",
                       "turn the sensor so that its z axis points up (component side up)"), figures
    if tilt > 15.0:
        return Finding(sensor, "gravity", NO_GO, f"z {mean[2]:+.2f} g, tilted {tilt:.0f}°",
                       "level the mount: z must point straight up"), figures
    if tilt > 5.0:
        loss = (1 - np.cos(np.radians(tilt))) * 100
        return Finding(sensor, "gravity", WARN, f"z {mean[2]:+.2f} g, tilted {tilt:.1f}°",
                       f"level the mount (the vertical reads {loss:.1f} % low)"), figures
    return Finding(sensor, "gravity", OK, f"z {mean[2]:+.3f} g, tilt {tilt:.1f}°"), figures


def _noise(sensor: str, acc: np.ndarray, dlpf_cfg: int | None) -> tuple[Finding, dict]:
    rms_g = acc.std(axis=0) / G0
    expected = datasheet_noise_g(dlpf_cfg)
    worst = float(rms_g.max())
    ratio = worst / expected
    figures = {"rms_mg": [round(float(v) * 1e3, 3) for v in rms_g],
               "datasheet_mg": round(expected * 1e3, 3)}
    value = (f"{worst * 1e3:.2f} mg r.m.s. (worst axis) vs datasheet {expected * 1e3:.2f} mg "
             f"({ratio:.1f}x)")
    if ratio > 2.0:
        return Finding(sensor, "noise", NO_GO, value,
                       "hold the rig still (engine off, nobody on it) and check again; if it "
                       "stays, the sensor is loose or bad"), figures
    if ratio < 0.1:
        return Finding(sensor, "noise", NO_GO, value,
                       "the sensor is stuck (values hardly change): power-cycle the rig, "
                       "check its I2C wiring"), figures
    return Finding(sensor, "noise", OK, value), figures


def _rate(s: RigSamples) -> tuple[list[Finding], dict]:
    out: list[Finding] = []
    figures: dict = {"configured_hz": s.rate_hz, "expected_hz": s.expected_rate_hz}
    if s.rate_hz is None:
        return [Finding("device", "rate", NO_GO, "no config frame: rate unknown",
                        "flash the tuktuk firmware")], figures
    if s.rate_hz != s.expected_rate_hz:
        out.append(Finding("device", "rate", NO_GO,
                           f"the device streams {s.rate_hz} Hz, the test plan expects "
                           f"{s.expected_rate_hz} Hz",
                           f"flash the tuktuk firmware for {s.expected_rate_hz} Hz, or check "
                           f"with --rate {s.rate_hz} if that rate is meant"))
    span_t = float(s.t[-1] - s.t[0]) if s.t.size > 1 else 0.0
    if span_t <= 0:
        out.append(Finding("device", "rate", NO_GO, "too few samples to measure the rate",
                           "check longer (--seconds)"))
        return out, figures
    device_hz = (s.seq_span - 1) / span_t
    host_span = s.host_s[1] - s.host_s[0]
    host_hz = (s.seq_span - 1) / host_span if host_span > 0 else float("nan")
    figures.update(device_clock_hz=round(device_hz, 3), laptop_clock_hz=round(host_hz, 3))
    dev_err = device_hz / s.rate_hz - 1
    host_err = host_hz / s.rate_hz - 1
    if abs(dev_err) > 0.01:
        out.append(Finding("device", "rate", NO_GO,
                           f"samples come {device_hz:.1f} Hz by the device clock, announced "
                           f"{s.rate_hz} Hz ({dev_err:+.1%})",
                           "the firmware's sample clock is off: flash the tuktuk firmware"))
    elif not abs(host_err) <= 0.03:
        out.append(Finding("device", "rate", WARN,
                           f"{host_hz:.1f} Hz by the laptop's clock vs {s.rate_hz} Hz announced "
                           f"({host_err:+.1%})",
                           "the link delivers in bursts or stalls: check longer, move closer"))
    if not out:
        out.append(Finding("device", "rate", OK,
                           f"{s.rate_hz} Hz announced, {device_hz:.1f} Hz by the device clock, "
                           f"{host_hz:.1f} Hz by the laptop's"))
    return out, figures


def _link(s: RigSamples) -> tuple[list[Finding], dict]:
    received = int(s.t.size)
    lost = max(0, int(s.seq_span) - received)
    share = lost / s.seq_span if s.seq_span else 1.0
    figures: dict = {"frames_sent": int(s.seq_span), "frames_received": received,
                     "lost_frames": lost, "crc_errors": int(s.crc_errors),
                     "link_drops": int(s.link_drops)}
    out: list[Finding] = []
    fix = ("bring the laptop within a few metres of the HC-05 with a clear line of sight, "
           "keep its antenna away from the metal frame, check its 5 V supply")
    value = f"{lost} of {s.seq_span} frames lost ({share:.2%}), {s.crc_errors} CRC errors"
    if s.arrival_s is not None and s.arrival_s.size == s.t.size and s.t.size > 1:
        delay = s.arrival_s - s.t
        spread_ms = float((np.percentile(delay, 99) - delay.min()) * 1e3)
        figures["delay_spread_ms"] = round(spread_ms, 1)
        value += f", delivery delay spread {spread_ms:.0f} ms"
    if s.link_drops:
        out.append(Finding("link", "loss", NO_GO, f"the link dropped {s.link_drops} time(s); "
                           + value, fix))
    elif share > 0.01 or s.crc_errors > 0.005 * max(1, s.seq_span):
        out.append(Finding("link", "loss", NO_GO, value, fix))
    elif share > 0.001 or s.crc_errors:
        out.append(Finding("link", "loss", WARN, value, fix))
    else:
        out.append(Finding("link", "loss", OK, value))
    return out, figures


def check_rig(samples: RigSamples) -> RigCheck:
    """Check both sensors and the link on a few seconds at rest; see the module for limits."""
    s = samples
    n = int(s.t.size)
    if n < 10:
        finding = Finding("link", "loss", NO_GO, f"only {n} samples arrived",
                          "check that the firmware runs and the port is the HC-05's")
        return RigCheck((finding,), n, 0.0, {})
    findings: list[Finding] = []
    figures: dict = {}
    for sensor, acc, whoami, missing in (("seat", s.seat, s.whoami_seat, s.sensor_missing[0]),
                                         ("diff", s.diff, s.whoami_diff, s.sensor_missing[1])):
        findings.append(_who_am_i(sensor, whoami))
        if missing > 0.01 * n:
            findings.append(Finding(sensor, "answers", NO_GO,
                                    f"{missing} of {n} frames say the sensor did not answer",
                                    "check its I2C wiring (SDA A4, SCL A5, 3.3 V, AD0)"))
            continue
        gravity, g_fig = _gravity(sensor, acc)
        noise, n_fig = _noise(sensor, acc, s.dlpf_cfg)
        findings += [gravity, noise]
        figures[sensor] = {**g_fig, **n_fig}
    rate, r_fig = _rate(s)
    link, l_fig = _link(s)
    findings += rate + link
    seconds = float(s.t[-1] - s.t[0])
    if s.requested_s and seconds < 0.8 * s.requested_s:
        findings.append(Finding("link", "window", WARN,
                                f"only {seconds:.1f} s of the {s.requested_s:g} s asked for "
                                "arrived in time", "check again; the figures rest on few samples"))
    figures["rate"], figures["link"] = r_fig, l_fig
    return RigCheck(tuple(findings), n, seconds, figures)
