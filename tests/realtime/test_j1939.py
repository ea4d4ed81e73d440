"""The shipped DBC and the J1939 helpers against values worked out by hand from the layouts (J1939DA as the public
open-source tables encode it: canscope's J1939DA 2018 extract, TopDrywer, Laixer/J1939; the project's own
Proprietary B messages as docs/realtime.md lists them), and the TSC1 receiver's semantics on decoded messages.

Hand values: raw = (value - offset) / scale, little-endian (Intel) from the start bit; unused bits are ones; a
field of all ones is "not available"."""

from __future__ import annotations

import pytest

from mobilecosim.realtime import j1939 as J

# (message, values, expected 29-bit id, expected bytes) worked out by hand:
HAND = [
    (
        # mode 1 (bits 0-1), conditions 0 (2-3), priority 0 (4-5), bits 6-7 unused -> 0b11000001 = 0xC1;
        # 1800 r/min / 0.125 = 14400 = 0x3840 -> 40 38; 50 % + 125 = 175 = 0xAF; bytes 4-7 unused
        "TSC1",
        {
            "EngOverrideCtrlMode": 1,
            "EngRqedSpeedCtrlConditions": 0,
            "OverrideCtrlModePriority": 0,
            "EngRqedSpeed_SpeedLimit": 1800.0,
            "EngRqedTorque_TorqueLimit": 50.0,
        },
        0x0C000027,
        "C14038AFFFFFFFFF",
    ),
    (
        # torque mode not available (low nibble F, high nibble unused F); 45 % -> 170 = 0xAA; 40 % -> 165 = 0xA5;
        # 1500 r/min -> 12000 = 0x2EE0 -> E0 2E; SA 0x00; byte 6 unused; 50 % -> 0xAF
        "EEC1",
        {
            "DriversDemandEngPercentTorque": 45.0,
            "ActualEngPercentTorque": 40.0,
            "EngSpeed": 1500.0,
            "SrcAddrssOfCtrllngDvcForEngCtrl": 0.0,
            "EngDemandPercentTorque": 50.0,
        },
        0x0CF00400,
        "FFAAA5E02E00FFAF",
    ),
    # pedal not available; 60 % -> 0x3C
    ("EEC2", {"EngPercentLoadAtCurrentSpeed": 60.0}, 0x0CF00300, "FFFF3CFFFFFFFFFF"),
    # 12.35 l/h / 0.05 = 247 = 0x00F7 -> F7 00; fuel economy not available
    ("LFE1", {"EngFuelRate": 12.35}, 0x18FEF200, "F700FFFFFFFFFFFF"),
    (
        # 150 bar -> 3000 = 0x0BB8; 135.5 bar -> 2710 = 0x0A96; 12.5 deg -> (12.5 + 32) / 0.001 = 44500 = 0xADD4;
        # 90 l/min -> 1800 = 0x0708
        "MC_HYD",
        {"DeliveryPressure": 150.0, "LsPressure": 135.5, "SwashAngle": 12.5, "DeliveredFlow": 90.0},
        0x18FF0000,
        "B80B960AD4AD0807",
    ),
    (
        # 120 l/min -> 2400 = 0x0960; 150 bar -> 0x0BB8; 50 % / 0.4 = 125 = 0x7D; 100 % -> 250 = 0xFA; 0 %; n/a
        "MC_LEVER",
        {"DemandFlow": 120.0, "LoadPressure": 150.0, "Lever1": 50.0, "Lever2": 100.0, "Lever3": 0.0},
        0x18FF0100,
        "6009B80B7DFA00FF",
    ),
    # 40 % -> 100 = 0x64; the other sections not available
    ("MC_CMD", {"SpoolCmd1": 40.0}, 0x18FF0227, "64FFFFFFFFFFFFFF"),
]


@pytest.mark.parametrize("name,values,cid,hexdata", HAND, ids=[h[0] for h in HAND])
def test_encode_matches_hand_values(name, values, cid, hexdata):
    got_id, data = J.encode(name, values)
    assert got_id == cid
    assert data.hex().upper() == hexdata


@pytest.mark.parametrize("name,values,cid,hexdata", HAND, ids=[h[0] for h in HAND])
def test_decode_gives_the_values_back(name, values, cid, hexdata):
    d = J.decode(cid, bytes.fromhex(hexdata))
    assert d.name == name
    m = J.message(name)
    for sig in m.signals:
        if sig.name in values:
            # the encoded raw value is the nearest integer: back within half a bit
            assert d.values[sig.name] == pytest.approx(values[sig.name], abs=sig.scale / 2)
        elif sig.maximum < ((1 << sig.length) - 1) * sig.scale + sig.offset:
            assert sig.name in d.not_available
        else:  # a field whose range takes every raw value (EEC1 torque mode): sent as ones, read as its top value
            assert d.values[sig.name] == sig.maximum


@pytest.mark.parametrize("name,values,cid,hexdata", HAND, ids=[h[0] for h in HAND])
def test_signal_bits_agree_with_cantools(name, values, cid, hexdata):
    """cantools encodes the same signal bits from the DBC (it writes zeros where this encoder writes the ones of
    unused and not-available fields)."""
    m = J.message(name)
    full = {s.name: values.get(s.name, 0.0 if s.offset >= 0 else s.offset) for s in m.signals}
    ours = int.from_bytes(J.encode(name, full)[1], "little")
    theirs = int.from_bytes(m.encode(full, scaling=True, strict=True), "little")
    mask = 0
    for s in m.signals:
        mask |= ((1 << s.length) - 1) << s.start
    assert ours & mask == theirs & mask


def test_identifiers():
    # PDU1 (PGN 0): the destination is not part of the PGN; PDU2 (PF >= 240): the group extension is
    assert J.pgn_of(0x0C000027) == J.PGN_TSC1
    assert J.destination_of(0x0C000027) == 0x00
    assert J.source_of(0x0C000027) == 0x27
    assert J.pgn_of(0x0CF00400) == J.PGN_EEC1 == 0xF004
    assert J.pgn_of(0x18FEF200) == J.PGN_LFE1 == 65266
    assert J.destination_of(0x18FEF200) is None
    # the same PGN from another source and priority is the same message
    assert J.decode(0x1CF00417, bytes(8)).name == "EEC1"
    assert J.frame_id(3, J.PGN_TSC1, 0x27, destination=0x00) == 0x0C000027
    assert J.frame_id(6, J.PGN_MC_HYD, 0x00) == 0x18FF0000
    assert J.decode(0x18FEEE00, bytes(8)) is None  # a PGN the DBC does not have


def test_out_of_range_and_not_available_fields():
    # speed raw 0xFB00 (above the operational 0xFAFF = 8031.875 r/min: J1939's error-indicator range), torque 0xFF
    d = J.decode(0x0C000027, bytes([0xC1, 0x00, 0xFB, 0xFF, 0xFF, 0xFF, 0xFF, 0xFF]))
    assert d.out_of_range == ["EngRqedSpeed_SpeedLimit"]
    assert "EngRqedTorque_TorqueLimit" in d.not_available
    assert d.values["EngOverrideCtrlMode"] == 1
    # a value outside the range is sent as not available
    _, data = J.encode("TSC1", {"EngOverrideCtrlMode": 1, "EngRqedSpeed_SpeedLimit": 9000.0})
    assert data[1:3] == b"\xff\xff"


def _tsc1(mode, speed=None, torque=None, sa=0x27):
    cid, data = J.encode(
        "TSC1",
        {"EngOverrideCtrlMode": mode, "EngRqedSpeed_SpeedLimit": speed, "EngRqedTorque_TorqueLimit": torque},
        source_address=sa,
        destination=0,
    )
    return J.decode(cid, data)


def test_tsc1_receiver_override_release_timeout():
    r = J.Tsc1Receiver(timeout_s=0.05)
    assert r.target_rpm(2200.0) == 2200.0 and not r.active
    r.receive(0.0, _tsc1(J.MODE_SPEED, 1500.0))
    assert r.active and r.target_rpm(2200.0) == 1500.0 and r.source_address == 0x27
    r.update(0.05)  # exactly the timeout: still in force
    assert r.active
    r.receive(0.05, _tsc1(J.MODE_SPEED, 1600.0))
    r.update(0.101)
    assert not r.active and r.counters.timeouts == 1 and r.target_rpm(2200.0) == 2200.0
    r.receive(0.2, _tsc1(J.MODE_SPEED_TORQUE_LIMIT, 2500.0, 40.0))
    assert r.target_rpm(2200.0) == 2200.0  # a speed limit above the machine's own target leaves it
    assert r.torque_limit_pct == 40.0
    r.receive(0.21, _tsc1(J.MODE_DISABLED))
    assert not r.active and r.counters.released == 1 and r.torque_limit_pct is None


def test_tsc1_receiver_ignores_and_counts_bad_fields():
    r = J.Tsc1Receiver()
    r.receive(0.0, _tsc1(J.MODE_SPEED, None))  # speed not available: ignored
    r.receive(0.0, _tsc1(J.MODE_SPEED_TORQUE_LIMIT))  # mode 3 without a speed
    r.receive(0.0, _tsc1(J.MODE_TORQUE, None, 30.0))  # torque control: not modelled
    assert not r.active
    c = r.counters
    assert (c.received, c.accepted, c.unsupported_mode) == (3, 0, 1)
    assert c.not_available >= 2


def test_bad_timeout_is_refused():
    with pytest.raises(J.InputError, match="tsc1_timeout_s"):
        J.Tsc1Receiver(timeout_s=0.0)
