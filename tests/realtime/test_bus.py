"""The loopback hub's framing (python-can's serial format: 0xAA, 4 timestamp bytes, DLC, 4 id bytes, data, 0xBB):
whole frames are passed on, a partial frame waits for its rest, bytes outside a frame are dropped; and frames go
between two members of a real hub on this machine (no timing asserted)."""

from __future__ import annotations

import time

import can
import pytest

from mobilecosim.errors import InputError
from mobilecosim.realtime.bus import _whole_frames, close_bus, open_bus, recv_now


def frame(dlc: int, fill: int) -> bytes:
    return bytes([0xAA, 0, 0, 0, 0, dlc, 0x27, 0, 0, 0x8C, *([fill] * dlc), 0xBB])


def test_whole_frames():
    a, b = frame(8, 1), frame(3, 2)
    buf = bytearray(b"\x00\x13" + a + b[:7])  # garbage, a whole frame, the start of another
    assert _whole_frames(buf) == [a]
    assert bytes(buf) == b[:7]
    buf += b[7:]
    assert _whole_frames(buf) == [b] and not buf
    bad = bytearray(frame(2, 5)[:-1] + b"\x00" + a)  # a frame without its end byte: resynchronised on the next
    assert _whole_frames(bad) == [a]


def test_hub_passes_frames_between_members():
    port = []
    a = open_bus("hub:0", hub_port_out=port)
    b = open_bus(f"tcp:127.0.0.1:{port[0]}", connect_timeout_s=5.0)
    try:
        sent = [can.Message(arbitration_id=0x18FF0000 + i, is_extended_id=True, data=bytes([i] * 8)) for i in range(3)]
        for m in sent:
            a.send(m)
        got = []
        t_end = time.monotonic() + 5.0
        while len(got) < 3 and time.monotonic() < t_end:
            m = recv_now(b)
            if m is None:
                time.sleep(0.01)
            else:
                got.append(m)
        assert [(m.arbitration_id, bytes(m.data), m.is_extended_id) for m in got] == [
            (m.arbitration_id, bytes(m.data), True) for m in sent
        ]
        assert recv_now(a) is None  # a member does not get its own frames back
    finally:
        close_bus(b)
        close_bus(a)


def test_bad_bus_specs():
    with pytest.raises(InputError, match="--bus nosuch"):
        open_bus("nosuch")
    with pytest.raises(InputError, match="PORT must be an integer"):
        open_bus("hub:x")
    with pytest.raises(InputError, match="cannot open the bus"):
        open_bus("tcp:127.0.0.1:1")  # nothing listens on port 1
    assert open_bus("none") is None and open_bus(None) is None
