"""``ViserClients``: websocket clients that speak viser's protocol, like browsers that render
instantly (tests and benchmarks measure the app where its users are).

Each connection first reports a camera, as a browser does (viser counts a client as
connected from its first ``ViewerCameraMessage``), then decodes every message window the
server sends (zstd-compressed msgpack, viser's wire format) and records the arrival time
of each window that moves the skeleton (``pose_times``: a node or bone pose message,
``Set(Bone)OrientationMessage`` or ``Set(Bone)PositionMessage``, of a node under
``/world/walker/``).  The first connection learns
the GUI elements' ids by label and can set a GUI value or click a button as the
browser's GUI does (a ``GuiUpdateMessage``).  All connections run in one asyncio thread
of their own.
"""

from __future__ import annotations

import asyncio
import socket
import threading
import time
from typing import Any

__all__ = ["POSE_PREFIX", "ViserClients"]

POSE_PREFIX = "/world/walker/"
STALLED_RCVBUF = 16 * 1024  # [bytes] socket receive buffer of a stalled connection
_POSE_TYPES = ("SetOrientationMessage", "SetPositionMessage", "SetBoneOrientationMessage",
               "SetBonePositionMessage")  # rigid segments, or the skinned body's bones


def _window(raw: bytes) -> dict[str, Any]:
    """One server window decoded (viser's hybrid format: two little-endian lengths, then
    a zstd frame of msgpack)."""
    import msgspec
    import zstandard

    n_inner = int.from_bytes(raw[0:8], "little")
    n_comp = int.from_bytes(raw[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(raw[16:16 + n_comp],
                                                    max_output_size=n_inner)
    return msgspec.msgpack.decode(inner)


def decode(raw: bytes) -> list[dict[str, Any]]:
    """The messages of one server window."""
    return list(_window(raw)["messages"])


def window_stamp(raw: bytes) -> float:
    """When the server encoded a window (its ``timestampSec``: the server's
    ``time.perf_counter``, the same clock as this process's when the server runs here)."""
    return float(_window(raw)["timestampSec"])


def _has_pose(raw: bytes) -> bool:
    """Whether a window moves the skeleton, without decoding it: the zstd frame is
    decompressed (cheap) and searched for the walker's node prefix."""
    import zstandard

    n_inner = int.from_bytes(raw[0:8], "little")
    n_comp = int.from_bytes(raw[8:16], "little")
    inner = zstandard.ZstdDecompressor().decompress(raw[16:16 + n_comp],
                                                    max_output_size=n_inner)
    return POSE_PREFIX.encode() in inner


class ViserClients:
    """``n`` clients of the viser server on ``port`` (``ready`` once all connected)."""

    def __init__(self, port: int, n: int = 1, *, timeout: float = 30.0, decode: bool = True,
                 stalled: int = 0, query: str = "", headers: dict[str, str] | None = None
                 ) -> None:
        import viser

        self.port = port
        self.url = f"ws://127.0.0.1:{port}/{query}"
        self.decode = decode
        self.stalled = stalled
        self.headers = dict(headers or {})
        self.proto = f"viser-v{viser.__version__}"
        self.n = n
        self.holding = [i >= n - stalled for i in range(n)]  # stalled: stops reading
        self.pose_times: list[list[float]] = [[] for _ in range(n)]  # perf_counter [s]
        self.windows = [0] * n
        self.stamps: list[list[float]] = [[] for _ in range(n)]  # stalled: windows' stamps
        self.bytes = [0] * n
        self.types: dict[str, int] = {}
        self.gui: dict[str, str] = {}  # label -> uuid (from the first client's stream)
        self.parent: dict[str, str] = {}  # label -> uuid of the container it is in
        self.kind: dict[str, str] = {}  # uuid -> message type ("GuiFolderMessage", ...)
        self.props: dict[str, dict[str, Any]] = {}  # uuid -> the latest GUI props seen
        self.errors: list[str] = []
        self.downloads: list[dict[str, Any]] = []  # FileTransferStartDownload messages seen
        self.files: dict[str, bytes] = {}  # file name -> content of completed downloads
        self._parts: dict[str, dict[int, bytes]] = {}
        self._out: asyncio.Queue[bytes] | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop = threading.Event()
        self._ready = threading.Event()
        self._connected = 0
        self.thread = threading.Thread(target=lambda: asyncio.run(self._main()),
                                       name="viser-clients", daemon=True)
        self.thread.start()
        if not self._ready.wait(timeout):
            raise TimeoutError(f"{self._connected}/{n} clients connected in {timeout} s")

    # -- driving the GUI --------------------------------------------------------------------
    def wait_for_gui(self, label: str, timeout: float = 30.0) -> str:
        t_end = time.monotonic() + timeout
        while label not in self.gui:
            if time.monotonic() > t_end:
                raise TimeoutError(f"no GUI element {label!r} seen")
            time.sleep(0.02)
        return self.gui[label]

    def set(self, label: str, value: Any) -> None:
        """Set the GUI element labelled ``label`` to ``value`` (True clicks a button)."""
        import msgspec
        from viser._messages import GuiUpdateMessage

        msg = GuiUpdateMessage(self.wait_for_gui(label), {"value": value})
        data = msgspec.msgpack.encode(msg.as_serializable_dict())
        assert self._loop is not None and self._out is not None
        self._loop.call_soon_threadsafe(self._out.put_nowait, data)

    def resume(self, i: int) -> None:
        """Connection ``i`` (a stalled one) reads again."""
        self.holding[i] = False

    def click(self, label: str) -> None:
        self.set(label, True)

    def send(self, message: Any) -> None:
        """Send a viser message object (any class, any field values) as a browser would."""
        import msgspec

        self.send_raw(msgspec.msgpack.encode(message.as_serializable_dict()))

    def send_raw(self, data: bytes) -> None:
        """Send one websocket frame of ``data`` on the first connection."""
        assert self._loop is not None and self._out is not None
        self._loop.call_soon_threadsafe(self._out.put_nowait, data)

    def prop(self, label: str, name: str) -> Any:
        """The latest value of the property ``name`` of the GUI element ``label``."""
        return self.props.get(self.wait_for_gui(label), {}).get(name)

    # -- measurements -----------------------------------------------------------------------
    def clear(self) -> None:
        for times in self.pose_times:
            times.clear()

    def pose_rates(self) -> list[tuple[float, float]]:
        """Per client: (pose updates per second, largest gap p99 [s]) since ``clear``."""
        import numpy as np

        out = []
        for times in self.pose_times:
            t = np.array(times)
            if t.size < 3:
                out.append((0.0, float("inf")))
                continue
            gaps = np.diff(t)
            out.append(((t.size - 1) / (t[-1] - t[0]), float(np.percentile(gaps, 99))))
        return out

    # -- the connections --------------------------------------------------------------------
    async def _one(self, i: int) -> None:
        import msgspec
        import websockets
        from viser._messages import ViewerCameraMessage

        camera = ViewerCameraMessage((1.0, 0.0, 0.0, 0.0), (2.2, -3.4, 1.5), 1.0, 0.01, 100.0,
                                     720, 1280, (0.0, 0.0, 0.85), (0.0, 0.0, 1.0))
        stalls = self.holding[i]
        sock = None
        if stalls:  # a small receive buffer: what backs up waits in the server, not here
            sock = socket.socket()
            sock.setsockopt(socket.SOL_SOCKET, socket.SO_RCVBUF, STALLED_RCVBUF)
            sock.setblocking(False)
            await asyncio.get_running_loop().sock_connect(sock, ("127.0.0.1", self.port))
        async with websockets.connect(self.url, subprotocols=[self.proto], max_size=None,
                                      additional_headers=self.headers or None,
                                      max_queue=1 if stalls else 16, sock=sock) as ws:
            await ws.send(msgspec.msgpack.encode(camera.as_serializable_dict()))
            self._connected += 1
            sender = asyncio.create_task(self._send(ws)) if i == 0 else None
            try:
                while not self._stop.is_set():
                    if self.holding[i] and self.windows[i]:  # not reading: sends back up
                        await asyncio.sleep(0.2)
                        continue
                    try:
                        raw = await asyncio.wait_for(ws.recv(), timeout=0.2)
                    except asyncio.TimeoutError:
                        continue
                    now = time.perf_counter()
                    self.windows[i] += 1
                    self.bytes[i] += len(raw)
                    if stalls:
                        self.stamps[i].append(window_stamp(raw))
                    if i == 0 or self.decode:
                        self._read(i, now, decode(raw))
                    elif _has_pose(raw):
                        self.pose_times[i].append(now)
            finally:
                if sender is not None:
                    sender.cancel()

    def _file_part(self, m: dict[str, Any]) -> None:
        parts = self._parts[m["transfer_uuid"]]
        parts[int(m["part_index"])] = bytes(m["content"])
        start = next(d for d in self.downloads if d["transfer_uuid"] == m["transfer_uuid"])
        if len(parts) == start["part_count"]:
            self.files[start["filename"]] = b"".join(parts[k] for k in sorted(parts))
            del self._parts[m["transfer_uuid"]]

    def _read(self, i: int, now: float, messages: list[dict[str, Any]]) -> None:
        pose = False
        for m in messages:
            kind = m.get("type", "")
            if i == 0:
                self.types[kind] = self.types.get(kind, 0) + 1
                label = (m.get("props") or {}).get("label") if isinstance(
                    m.get("props"), dict) else None
                if kind == "FileTransferStartDownload":
                    self.downloads.append(m)
                    self._parts[m["transfer_uuid"]] = {}
                elif kind == "FileTransferPart" and m.get("transfer_uuid") in self._parts:
                    self._file_part(m)
                if kind == "GuiUpdateMessage":
                    self.props.setdefault(m["uuid"], {}).update(m.get("updates") or {})
                elif kind.startswith("Gui") and "uuid" in m:
                    self.kind.setdefault(m["uuid"], kind)
                    if isinstance(m.get("props"), dict):
                        self.props.setdefault(m["uuid"], {}).update(m["props"])
                    if label:
                        self.gui.setdefault(label, m["uuid"])
                        self.parent.setdefault(label, m.get("container_uuid", ""))
            if kind in _POSE_TYPES and str(m.get("name", "")).startswith(POSE_PREFIX):
                pose = True
        if pose:
            self.pose_times[i].append(now)

    async def _send(self, ws: Any) -> None:
        assert self._out is not None
        while True:
            await ws.send(await self._out.get())

    async def _main(self) -> None:
        self._loop = asyncio.get_running_loop()
        self._out = asyncio.Queue()
        tasks = [asyncio.create_task(self._one(i)) for i in range(self.n)]
        while self._connected < self.n and not all(t.done() for t in tasks):
            await asyncio.sleep(0.01)
        self._ready.set()
        for r in await asyncio.gather(*tasks, return_exceptions=True):
            if isinstance(r, BaseException):
                self.errors.append(f"{type(r).__name__}: {r}")

    def close(self) -> None:
        self._stop.set()
        self.thread.join(10)
