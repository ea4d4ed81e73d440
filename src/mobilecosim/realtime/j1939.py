"""SAE J1939 on CAN for the simulated machine: identifiers, the shipped DBC file, and the engine's TSC1 semantics.

Layouts: the DBC file ``mobilecosim_j1939.dbc`` beside this module (written for this package; TSC1, EEC1, EEC2, LFE1
as the public open-source J1939 tables encode them -- the J1939DA 2018 extract in OlegShishlyannikov/canscope
``thirdparty/j1939da_2018.csv``, nelisbrink/TopDrywer ``signals_j1939.h``, Laixer/J1939 ``src/spn.rs``; normative:
SAE J1939-71 / J1939DA, not copied -- and three Proprietary B messages of the project's own for the hydraulics).

29-bit identifier: priority << 26 | PF << 16 | PS << 8 | SA (J1939-21). PF < 240 (PDU1): PS is the destination
address; PF >= 240 (PDU2): PS is the group extension and the PGN includes it. A receiver identifies a message by its
PGN, whatever the source address and priority (:func:`pgn_of`).

Conventions of J1939-71 applied by :func:`decode`: a field whose raw value is all ones is "not available" (a sender
that does not support it sends it so), values above the signal's operational range (the J1939 ranges 0-0xFA of a
byte, 0-0xFAFF of a word are the data; above them error and not-available indicators) are "out of range"; both are
returned apart from the valid values, so that the receiver ignores and counts them. A field whose range takes every
raw value (the 2-bit TSC1 fields: override mode 3 is speed/torque limit control; the 4-bit torque mode) has no
such code: all ones is a value. Unused bits are sent as ones (:func:`encode`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from importlib import resources

from mobilecosim.errors import InputError

DBC_NAME = "mobilecosim_j1939.dbc"

# source addresses (J1939 preferred addresses: 0x00 engine #1; assumed 0x27 for the machine controller, the
# requester of the public TSC1 example 0x0C000027)
SA_ENGINE = 0x00
SA_CONTROLLER = 0x27

PGN_TSC1 = 0
PGN_EEC1 = 61444
PGN_EEC2 = 61443
PGN_LFE1 = 65266
PGN_MC_HYD = 65280  # Proprietary B (65280-65535): the project's hydraulics message
PGN_MC_LEVER = 65281
PGN_MC_CMD = 65282

# transmission periods [s] (J1939-71 rates as the public tables give them: TSC1 to the engine 10 ms, EEC1 10-50 ms
# (engine-speed dependent; 10 ms here), EEC2 50 ms, LFE1 100 ms; the proprietary messages at the control rate)
PERIOD_S = {"TSC1": 0.01, "EEC1": 0.01, "EEC2": 0.05, "LFE1": 0.1, "MC_HYD": 0.01, "MC_LEVER": 0.01, "MC_CMD": 0.01}

# TSC1 engine override control mode (SPN 695)
MODE_DISABLED, MODE_SPEED, MODE_TORQUE, MODE_SPEED_TORQUE_LIMIT = 0, 1, 2, 3

# TSC1 timeout: J1939DA (as quoted in the canscope extract) says only that the engine returns to its own control
# "after a defined timeout" when the messages stop; engine ECUs log it as a fault of its own (e.g. MTU/SISU EEM4
# fault SPN 898 FMI 8 "Speed Control (TSC1) timeout"). Assumed here: 5 missed periods of the 10 ms TSC1 rate.
TSC1_TIMEOUT_S = 0.05


def frame_id(priority: int, pgn: int, source_address: int, destination: int = 0xFF) -> int:
    """The 29-bit identifier of a J1939 message (PDU1 PGNs take ``destination`` in PS, PDU2 PGNs carry their
    group extension there)."""
    if not (0 <= priority <= 7 and 0 <= pgn < 1 << 18 and 0 <= source_address <= 0xFF and 0 <= destination <= 0xFF):
        raise InputError(
            f"J1939 identifier: priority={priority} (0-7), pgn={pgn} (0-262143), source_address={source_address} "
            f"and destination={destination} (0-255)"
        )
    pf = (pgn >> 8) & 0xFF
    if pf < 240:
        pgn = (pgn & 0x3FF00) | destination
    return priority << 26 | pgn << 8 | source_address


def pgn_of(can_id: int) -> int:
    """The PGN of a 29-bit identifier (PDU1: the destination byte is not part of it)."""
    pgn = (can_id >> 8) & 0x3FFFF
    if ((pgn >> 8) & 0xFF) < 240:
        pgn &= 0x3FF00
    return pgn


def source_of(can_id: int) -> int:
    """The source address of a 29-bit identifier."""
    return can_id & 0xFF


def destination_of(can_id: int) -> int | None:
    """The destination address of a PDU1 identifier (None for a broadcast PDU2 message)."""
    pf = (can_id >> 16) & 0xFF
    return (can_id >> 8) & 0xFF if pf < 240 else None


_DB = None


def database():
    """The shipped DBC file as a cantools database (loaded once)."""
    global _DB
    if _DB is None:
        import cantools

        text = resources.files("mobilecosim.realtime").joinpath(DBC_NAME).read_text(encoding="utf-8")
        _DB = cantools.database.load_string(text, database_format="dbc")
        _DB.by_pgn = {pgn_of(m.frame_id): m for m in _DB.messages}
    return _DB


def message(name: str):
    """A message of the shipped DBC by name (TSC1, EEC1, EEC2, LFE1, MC_HYD, MC_LEVER, MC_CMD)."""
    return database().get_message_by_name(name)


def _raw_limits(sig) -> tuple[int, int]:
    """(all-ones raw value, largest raw value of the operational range) of a signal."""
    ones = (1 << sig.length) - 1
    hi = ones if sig.maximum is None else int(math.floor((sig.maximum - sig.offset) / sig.scale + 1e-9))
    return ones, min(hi, ones)


def encode(name: str, values: dict[str, float], source_address: int | None = None, destination: int | None = None):
    """(29-bit id, 8 data bytes) of message ``name`` with ``values`` in the DBC units; a signal left out, or a
    value that is None, NaN or outside its range, is sent as "not available" (all ones); unused bits are ones.
    ``source_address`` and (PDU1 messages) ``destination``: default the DBC's (engine 0x00, controller 0x27)."""
    m = message(name)
    raw = 0
    used = 0
    for sig in m.signals:
        ones, hi = _raw_limits(sig)
        v = values.get(sig.name)
        r = ones
        if v is not None and math.isfinite(v):
            x = round((float(v) - sig.offset) / sig.scale)
            if 0 <= x <= hi:
                r = int(x)
        raw |= r << sig.start
        used |= ones << sig.start
    raw |= ((1 << (8 * m.length)) - 1) & ~used
    data = raw.to_bytes(m.length, "little")
    prio = (m.frame_id >> 26) & 0x7
    sa = source_of(m.frame_id) if source_address is None else source_address
    if destination is None:
        destination = destination_of(m.frame_id)
    return frame_id(prio, pgn_of(m.frame_id), sa, 0xFF if destination is None else destination), data


@dataclass
class Decoded:
    """A received message: its name, PGN, source address, the valid signal values (DBC units), and the names of
    the signals that were "not available" or out of range (ignored)."""

    name: str
    pgn: int
    source_address: int
    values: dict[str, float] = field(default_factory=dict)
    not_available: list[str] = field(default_factory=list)
    out_of_range: list[str] = field(default_factory=list)


def decode(can_id: int, data: bytes) -> Decoded | None:
    """A frame by its PGN (any priority and source address); None when the PGN is not in the DBC. A frame shorter
    than the message's length decodes its complete signals and reports the rest as not available."""
    db = database()
    pgn = pgn_of(can_id)
    m = db.by_pgn.get(pgn)
    if m is None:
        return None
    out = Decoded(m.name, pgn, source_of(can_id))
    raw = int.from_bytes(bytes(data), "little")
    n_bits = 8 * len(data)
    for sig in m.signals:
        if sig.start + sig.length > n_bits:
            out.not_available.append(sig.name)
            continue
        ones, hi = _raw_limits(sig)
        r = (raw >> sig.start) & ones
        if r > hi and r == ones:
            out.not_available.append(sig.name)
        elif r > hi:
            out.out_of_range.append(sig.name)
        else:
            out.values[sig.name] = r * sig.scale + sig.offset
    return out


@dataclass
class Tsc1Counters:
    """What the engine's TSC1 receiver saw: messages, accepted requests, ignored fields by kind, timeouts,
    releases by an override-disabled message, requests in an unsupported mode, frames of unknown PGN and
    malformed frames (not an extended 29-bit frame, shorter than the message)."""

    received: int = 0
    accepted: int = 0
    not_available: int = 0
    out_of_range: int = 0
    timeouts: int = 0
    released: int = 0
    unsupported_mode: int = 0
    unknown_pgn: int = 0
    malformed: int = 0

    def as_dict(self) -> dict[str, int]:
        return dict(self.__dict__)


class Tsc1Receiver:
    """The engine side of TSC1 (SPN 695, 898, 518): speed control overrides the governor's target while messages
    keep coming; control returns to the machine's own target on an override-disabled message (mode 0) or when no
    message came for ``timeout_s`` (:data:`TSC1_TIMEOUT_S`). A torque limit (SPN 518; modes 1-3, a value that is
    not "not available") limits the fuel. Fields that are not available or out of range are ignored and counted;
    a message whose mode is not available keeps the last state (and refreshes nothing); torque control (mode 2)
    is not modelled (the governor stays a speed governor): counted as unsupported and ignored."""

    def __init__(self, timeout_s: float = TSC1_TIMEOUT_S):
        if not (timeout_s > 0 and math.isfinite(timeout_s)):
            raise InputError(f"tsc1_timeout_s={timeout_s!r} s must be a positive number of seconds")
        self.timeout_s = float(timeout_s)
        self.mode = MODE_DISABLED
        self.speed_rpm: float | None = None
        self.torque_limit_pct: float | None = None
        self.source_address: int | None = None
        self.t_last: float | None = None
        self.counters = Tsc1Counters()

    def receive(self, t_s: float, d: Decoded) -> None:
        """One decoded TSC1 at time ``t_s`` [s] (the frame start at which it was read)."""
        c = self.counters
        c.received += 1
        c.not_available += len(d.not_available)
        c.out_of_range += len(d.out_of_range)
        mode = d.values.get("EngOverrideCtrlMode")
        if mode is None:
            return
        mode = int(mode)
        if mode == MODE_DISABLED:
            if self.mode != MODE_DISABLED:
                c.released += 1
            self._release()
            return
        speed = d.values.get("EngRqedSpeed_SpeedLimit")
        torque = d.values.get("EngRqedTorque_TorqueLimit")
        if mode in (MODE_SPEED, MODE_SPEED_TORQUE_LIMIT) and speed is None:
            return  # a speed mode without a usable speed: ignored (counted above)
        if mode == MODE_TORQUE:
            c.unsupported_mode += 1  # torque control (the engine delivers a requested torque): not modelled
            return
        c.accepted += 1
        self.mode = mode
        self.speed_rpm = speed if mode in (MODE_SPEED, MODE_SPEED_TORQUE_LIMIT) else None
        self.torque_limit_pct = torque if torque is not None and torque >= 0.0 else None
        self.source_address = d.source_address
        self.t_last = float(t_s)

    def _release(self) -> None:
        self.mode, self.speed_rpm, self.torque_limit_pct, self.source_address, self.t_last = (
            MODE_DISABLED,
            None,
            None,
            None,
            None,
        )

    def update(self, t_s: float) -> None:
        """The timeout check at time ``t_s`` [s]: no accepted message for longer than ``timeout_s`` -> release."""
        if self.t_last is not None and t_s - self.t_last > self.timeout_s + 1e-12:
            self.counters.timeouts += 1
            self._release()

    def target_rpm(self, own_rpm: float) -> float:
        """The governor's target [r/min]: the requested speed in speed control (mode 1) and speed/torque-limit
        control (mode 3: the request is a limit on the machine's own target: the lower), else ``own_rpm``."""
        if self.mode == MODE_SPEED and self.speed_rpm is not None:
            return self.speed_rpm
        if self.mode == MODE_SPEED_TORQUE_LIMIT and self.speed_rpm is not None:
            return min(self.speed_rpm, own_rpm)
        return own_rpm

    @property
    def active(self) -> bool:
        """True while an external requester is in control."""
        return self.mode != MODE_DISABLED
