"""Opening a python-can bus from a short spec, and a loopback TCP hub that joins processes on one machine.

Specs (``--bus``):

- ``virtual[:CHANNEL]``: python-can's in-process bus (tests, an in-process controller);
- ``socketcan:CHANNEL``: a Linux kernel CAN device (``can0`` of an adapter, ``vcan0``), for a real ECU;
- ``hub:PORT``: start a TCP hub on 127.0.0.1:PORT in this process and join it (the machine's side of a
  two-process loop); ``tcp:HOST:PORT``: join such a hub (the controller's side). Both ends use python-can's
  ``serial`` interface on a pyserial ``socket://`` URL, which carries the interface's frame format (0xAA,
  timestamp, DLC, identifier, data, 0xBB) over the socket; the hub passes every whole frame from one member to all
  the others;
- ``INTERFACE:CHANNEL`` for any other python-can interface (``udp_multicast:239.74.163.2``, ``pcan:PCAN_USBBUS1``,
  ``kvaser:0``, ``slcan:/dev/ttyACM0``...), passed to ``can.Bus(interface=..., channel=...)``.
"""

from __future__ import annotations

import select
import socket
import threading
import time

from mobilecosim.errors import InputError

BUS_HELP = (
    "bus: none, virtual[:CHANNEL], socketcan:CHANNEL, hub:PORT (start a loopback hub and join it), "
    "tcp:HOST:PORT (join a hub), or INTERFACE:CHANNEL of python-can"
)
SERIAL_READ_TIMEOUT_S = 0.05  # completing a frame whose first byte has arrived (a whole frame is one write)
FRAME_START, FRAME_END = 0xAA, 0xBB  # python-can serial interface framing
CONNECT_RETRY_S = 0.2  # between attempts to join a hub that is not listening yet


class TcpHub:
    """A loopback TCP hub on 127.0.0.1:``port`` (0: any free port, see ``port`` after start): every whole frame
    of python-can's serial format that one member sends goes to every other member. Runs in a daemon thread."""

    def __init__(self, port: int = 0, host: str = "127.0.0.1"):
        self._srv = socket.socket(socket.AF_INET, socket.SOCK_STREAM)
        self._srv.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
        try:
            self._srv.bind((host, int(port)))
        except OSError as exc:
            self._srv.close()
            raise InputError(f"--bus hub:{port}: cannot listen on {host}:{port} ({exc.strerror})") from None
        self._srv.listen(8)
        self.host, self.port = host, self._srv.getsockname()[1]
        self._members: dict[socket.socket, bytearray] = {}
        self._stop = False
        self._thread = threading.Thread(target=self._serve, name="mobilecosim-can-hub", daemon=True)
        self._thread.start()

    def _serve(self) -> None:
        while not self._stop:
            socks = [self._srv, *self._members]
            try:
                ready, _, _ = select.select(socks, [], [], 0.1)
            except (OSError, ValueError):
                return
            for s in ready:
                if s is self._srv:
                    try:
                        c, _ = self._srv.accept()
                    except OSError:
                        return
                    c.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
                    self._members[c] = bytearray()
                    continue
                try:
                    chunk = s.recv(65536)
                except OSError:
                    chunk = b""
                if not chunk:
                    self._members.pop(s, None)
                    s.close()
                    continue
                buf = self._members[s]
                buf += chunk
                for frame in _whole_frames(buf):
                    for other in list(self._members):
                        if other is not s:
                            try:
                                other.sendall(frame)
                            except OSError:
                                self._members.pop(other, None)

    def close(self) -> None:
        """Stop serving and close every connection."""
        self._stop = True
        self._thread.join(timeout=1.0)
        for s in list(self._members):
            s.close()
        self._srv.close()


def _whole_frames(buf: bytearray):
    """Take the whole frames (0xAA, 4 timestamp bytes, DLC, 4 id bytes, data, 0xBB) off the front of ``buf``;
    bytes before a frame start are dropped."""
    out = []
    while buf:
        if buf[0] != FRAME_START:
            i = buf.find(bytes([FRAME_START]))
            del buf[: len(buf) if i < 0 else i]
            continue
        if len(buf) < 6:
            break
        n = 11 + min(buf[5], 8)
        if len(buf) < n:
            break
        if buf[n - 1] != FRAME_END:
            del buf[0]
            continue
        out.append(bytes(buf[:n]))
        del buf[:n]
    return out


def open_bus(spec: str | None, *, hub_port_out: list | None = None, connect_timeout_s: float = 0.0):
    """A python-can bus for ``spec`` (module docstring; None or 'none': no bus -> None). A bus that cannot be
    opened (no such device, an address family the kernel lacks) is an InputError naming the spec.
    ``connect_timeout_s``: for ``tcp:``, keep trying this long while the hub is not listening yet."""
    if spec is None or str(spec).strip().lower() in ("", "none"):
        return None
    import can

    s = str(spec).strip()
    kind, _, rest = s.partition(":")
    hub = None
    try:
        if kind == "virtual":
            bus = can.Bus(interface="virtual", channel=rest or "mobilecosim", receive_own_messages=False)
        elif kind in ("hub", "tcp"):
            if kind == "hub":
                try:
                    port = int(rest or "0")
                except ValueError:
                    raise InputError(f"--bus {s}: PORT must be an integer (0: any free port)") from None
                hub = TcpHub(port)
                host, port = hub.host, hub.port
                if hub_port_out is not None:
                    hub_port_out.append(port)
            else:
                host, _, p = rest.rpartition(":")
                try:
                    port = int(p)
                except ValueError:
                    raise InputError(f"--bus {s}: write tcp:HOST:PORT (e.g. tcp:127.0.0.1:29536)") from None
                host = host or "127.0.0.1"
            t_end = time.monotonic() + connect_timeout_s
            while True:
                try:
                    bus = can.Bus(interface="serial", channel=f"socket://{host}:{port}", timeout=SERIAL_READ_TIMEOUT_S)
                    break
                except (can.CanError, OSError):
                    if hub is not None or time.monotonic() >= t_end:
                        raise
                    time.sleep(CONNECT_RETRY_S)
            bus._mobilecosim_select = True
            # small frames go out at once: without TCP_NODELAY, Nagle's algorithm holds a frame written while the
            # previous one is unacknowledged, and loopback's delayed acknowledgement makes that tens of ms
            sock = getattr(getattr(bus, "_ser", None), "_socket", None)
            if sock is not None:
                sock.setsockopt(socket.IPPROTO_TCP, socket.TCP_NODELAY, 1)
        elif rest:
            bus = can.Bus(interface=kind, channel=rest)
        else:
            raise InputError(f"--bus {s}: unknown; {BUS_HELP}")
    except InputError:
        if hub is not None:
            hub.close()
        raise
    except (can.CanError, OSError, ValueError, ImportError, NotImplementedError) as exc:
        if hub is not None:
            hub.close()
        raise InputError(f"--bus {s}: cannot open the bus ({' '.join(str(exc).split())})") from None
    bus._mobilecosim_hub = hub
    return bus


def recv_now(bus):
    """The next frame already received on ``bus`` (None when there is none), without waiting."""
    if getattr(bus, "_mobilecosim_select", False):
        ready, _, _ = select.select([bus.fileno()], [], [], 0.0)
        if not ready:
            return None
        return bus.recv(timeout=SERIAL_READ_TIMEOUT_S)
    return bus.recv(timeout=0.0)


def close_bus(bus) -> None:
    """Shut the bus down (and the hub this process started for it)."""
    if bus is None:
        return
    bus.shutdown()
    hub = getattr(bus, "_mobilecosim_hub", None)
    if hub is not None:
        hub.close()
