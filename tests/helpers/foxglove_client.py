"""A minimal client of the Foxglove WebSocket protocol (ws-protocol v1) for the live-view tests, on tornado's
WebSocket client: reads the server's ``advertise`` operations, subscribes to topics, collects their binary
``Message Data`` frames (opcode 1: u32 subscription id, u64 log time [ns], payload)."""
import asyncio
import json
import os
import struct
import threading
import time

SUBPROTOCOL = "foxglove.sdk.v1"   # what foxglove-sdk 0.30 accepts (ws-protocol v1 operations)
MESSAGE_DATA = 0x01
UNKNOWN_CHANNEL = "Unknown channel ID: "   # the status message of a refused subscription


class FoxgloveClient(threading.Thread):
    """Connects to ``ws://host:port`` (retrying until ``connect_timeout_s``), subscribes to ``topics`` as they
    are advertised and keeps up to ``want`` messages per topic: ``messages[topic] = [(log_time_ns, payload)]``,
    ``channels[topic]`` = the advertised channel (encoding, schemaName, schema, schemaEncoding).
    ``topics = None``: every advertised channel, counted in ``received`` (nothing kept) until the server closes
    or ``run_timeout_s``."""

    def __init__(self, port: int, topics, want: int = 5, host: str = "127.0.0.1", connect_timeout_s: float = 120.0,
                 run_timeout_s: float = 300.0, nice: int = 0):
        super().__init__(daemon=True)
        self.nice = nice          # Linux: lower this thread's CPU priority (a viewer is not the bench)
        self.url = f"ws://{host}:{port}"
        self.all = topics is None
        self.topics = [] if topics is None else list(topics)
        self.want = want
        self.received = 0
        self.connect_timeout_s = connect_timeout_s
        self.run_timeout_s = run_timeout_s
        self.channels: dict = {}
        self.messages: dict = {t: [] for t in self.topics}
        self.server_info: dict | None = None
        self.error: BaseException | None = None

    def done(self) -> bool:
        if self.all:
            return False
        return all(len(self.messages[t]) >= self.want for t in self.topics)

    def run(self) -> None:
        if self.nice:
            os.setpriority(os.PRIO_PROCESS, threading.get_native_id(), self.nice)
        try:
            asyncio.run(self._main())
        except BaseException as exc:  # reported by the test
            self.error = exc

    async def _connect(self):
        from tornado.websocket import websocket_connect

        deadline = time.monotonic() + self.connect_timeout_s
        while True:
            try:
                return await websocket_connect(self.url, subprotocols=[SUBPROTOCOL])
            except OSError:
                if time.monotonic() > deadline:
                    raise
                await asyncio.sleep(0.2)

    async def _main(self) -> None:
        conn = await self._connect()
        subs: dict[int, str] = {}
        since: dict[str, float] = {}   # topics subscribed that sent nothing yet: when (re)subscribed
        next_id = 1

        async def subscribe(topic: str, channel_id: int) -> None:
            nonlocal next_id
            subs[next_id] = topic
            since[topic] = time.monotonic()
            await conn.write_message(json.dumps({"op": "subscribe", "subscriptions": [
                {"id": next_id, "channelId": channel_id}]}))
            next_id += 1

        asyncio.get_running_loop().call_later(self.run_timeout_s, conn.close)   # read_message then gives None
        try:
            while not self.done():
                # a subscription sent right after the advertisement can reach the server before it knows the
                # channel ("unknown channel"): subscribe again when nothing came for a while
                for topic, t in list(since.items()):
                    if time.monotonic() - t > 3.0:
                        old = [i for i, tp in subs.items() if tp == topic]
                        for i in old:
                            del subs[i]
                        await conn.write_message(json.dumps({"op": "unsubscribe", "subscriptionIds": old}))
                        await subscribe(topic, self.channels[topic]["id"])
                if since:            # a timeout only while some topic is still silent: it costs per frame
                    try:
                        frame = await asyncio.wait_for(conn.read_message(), timeout=1.0)
                    except asyncio.TimeoutError:
                        continue
                else:
                    frame = await conn.read_message()
                if frame is None:
                    break
                if isinstance(frame, str):
                    op = json.loads(frame)
                    if op.get("op") == "serverInfo":
                        self.server_info = op
                    elif op.get("op") == "status" and str(op.get("message", "")).startswith(UNKNOWN_CHANNEL):
                        # foxglove-sdk sends the advertisement before it enters the channel into the client's
                        # map (connected_client.rs, advertise_channels), so a subscription sent at once can be
                        # refused with this status: subscribe to that channel again
                        channel_id = int(op["message"][len(UNKNOWN_CHANNEL):])
                        for topic, ch in self.channels.items():
                            if ch["id"] == channel_id and topic in since:
                                await asyncio.sleep(0.05)
                                await subscribe(topic, channel_id)
                    elif op.get("op") == "advertise":
                        new = []
                        for ch in op["channels"]:
                            if (self.all or ch["topic"] in self.topics) and ch["topic"] not in self.channels:
                                self.channels[ch["topic"]] = ch
                                subs[next_id] = ch["topic"]
                                since[ch["topic"]] = time.monotonic()
                                new.append({"id": next_id, "channelId": ch["id"]})
                                next_id += 1
                        if new:
                            await conn.write_message(json.dumps({"op": "subscribe", "subscriptions": new}))
                    continue
                if frame[0] == MESSAGE_DATA:
                    self.received += 1
                    sub_id, log_time = struct.unpack_from("<IQ", frame, 1)
                    topic = subs.get(sub_id)
                    if topic is None:
                        continue
                    since.pop(topic, None)
                    kept = self.messages.get(topic)
                    if kept is not None and len(kept) < self.want:
                        kept.append((log_time, bytes(frame[13:])))
        finally:
            conn.close()


class FrameCounter(threading.Thread):
    """A Foxglove client that subscribes to every channel advertised and counts the ``Message Data`` frames,
    spending as little CPU as a Python client can: a blocking socket read in large chunks, only the WebSocket
    frame headers parsed (RFC 6455: the server's frames are not masked; the client's must be). For the live
    view's benchmark, where the client stands for the Foxglove app on another machine but has to share the
    bench's cores: the tornado client above needs ~75 µs of CPU a frame, which the benchmark would charge to
    the live view. ``received`` counts frames, ``bytes_received`` their payloads."""

    def __init__(self, port: int, host: str = "127.0.0.1", connect_timeout_s: float = 120.0,
                 run_timeout_s: float = 600.0, sched_idle: bool = False):
        super().__init__(daemon=True)
        self.address = (host, port)
        self.connect_timeout_s = connect_timeout_s
        self.run_timeout_s = run_timeout_s
        self.sched_idle = sched_idle
        self.received = 0
        self.bytes_received = 0
        self.channels: dict[int, str] = {}     # channel id -> topic
        self._subscriptions = 0                # subscription ids handed out (1, 2, ...)
        self.error: BaseException | None = None

    def run(self) -> None:
        if self.sched_idle:
            os.sched_setscheduler(threading.get_native_id(), os.SCHED_IDLE, os.sched_param(0))
        try:
            self._count(*self._connect())
        except BaseException as exc:  # reported by the caller
            self.error = exc

    def _connect(self):
        import base64
        import socket

        deadline = time.monotonic() + self.connect_timeout_s
        while True:
            try:
                sock = socket.create_connection(self.address, timeout=5.0)
                break
            except OSError:
                if time.monotonic() > deadline:
                    raise
                time.sleep(0.2)
        key = base64.b64encode(os.urandom(16)).decode()
        sock.sendall((f"GET / HTTP/1.1\r\nHost: {self.address[0]}:{self.address[1]}\r\nUpgrade: websocket\r\n"
                      f"Connection: Upgrade\r\nSec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
                      f"Sec-WebSocket-Protocol: {SUBPROTOCOL}\r\n\r\n").encode())
        reply = b""
        while b"\r\n\r\n" not in reply:
            chunk = sock.recv(4096)
            if not chunk:
                raise ConnectionError(f"the server closed the connection during the handshake: {reply!r}")
            reply += chunk
        head, _, rest = reply.partition(b"\r\n\r\n")
        if not head.startswith(b"HTTP/1.1 101"):
            raise ConnectionError(f"WebSocket handshake refused: {head.splitlines()[0]!r}")
        return sock, rest   # rest: what came after the handshake's reply

    def _send(self, sock, opcode: int, payload: bytes) -> None:
        mask = os.urandom(4)
        n = len(payload)
        head = bytes([0x80 | opcode]) + (bytes([0x80 | n]) if n < 126 else
                                         bytes([0x80 | 126]) + n.to_bytes(2, "big") if n < 65536 else
                                         bytes([0x80 | 127]) + n.to_bytes(8, "big"))
        body = bytes(b ^ mask[i % 4] for i, b in enumerate(payload))
        sock.sendall(head + mask + body)

    def _subscribe(self, sock, channel_ids) -> None:
        subs = [{"id": self._subscriptions + i + 1, "channelId": c} for i, c in enumerate(channel_ids)]
        self._subscriptions += len(subs)
        self._send(sock, 0x1, json.dumps({"op": "subscribe", "subscriptions": subs}).encode())

    def _on_text(self, sock, text: bytes) -> None:
        op = json.loads(text)
        if op.get("op") == "advertise":
            new = [ch["id"] for ch in op["channels"] if ch["id"] not in self.channels]
            self.channels.update({ch["id"]: ch["topic"] for ch in op["channels"]})
            if new:
                self._subscribe(sock, new)
        elif op.get("op") == "status" and str(op.get("message", "")).startswith(UNKNOWN_CHANNEL):
            time.sleep(0.05)   # advertised before the server could take a subscription (see FoxgloveClient)
            self._subscribe(sock, [int(op["message"][len(UNKNOWN_CHANNEL):])])

    def _count(self, sock, rest: bytes) -> None:
        sock.settimeout(self.run_timeout_s)
        buf, pos = bytearray(rest), 0
        try:
            while True:
                while True:                          # every whole frame in buf
                    have = len(buf) - pos
                    if have < 2:
                        break
                    b0, n, h = buf[pos], buf[pos + 1] & 0x7F, 2
                    if n == 126:
                        if have < 4:
                            break
                        n, h = int.from_bytes(buf[pos + 2:pos + 4], "big"), 4
                    elif n == 127:
                        if have < 10:
                            break
                        n, h = int.from_bytes(buf[pos + 2:pos + 10], "big"), 10
                    if have < h + n:
                        break
                    opcode, start = b0 & 0x0F, pos + h
                    pos = start + n
                    if opcode == 0x2 and n and buf[start] == MESSAGE_DATA:
                        self.received += 1
                        self.bytes_received += n
                    elif opcode == 0x1:
                        self._on_text(sock, bytes(buf[start:pos]))
                    elif opcode == 0x9:
                        self._send(sock, 0xA, bytes(buf[start:pos]))   # pong
                    elif opcode == 0x8:
                        return
                del buf[:pos]
                pos = 0
                chunk = sock.recv(1 << 18)
                if not chunk:
                    return
                buf += chunk
        except TimeoutError:
            return
        finally:
            sock.close()
