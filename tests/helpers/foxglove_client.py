"""A minimal client of the Foxglove WebSocket protocol (ws-protocol v1) for the live-view tests, on tornado's
WebSocket client: reads the server's ``advertise`` operations, subscribes to topics, collects their binary
``Message Data`` frames (opcode 1: u32 subscription id, u64 log time [ns], payload)."""
import asyncio
import json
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
        import os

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
        since: dict[str, float] = {}
        next_id = 1
        deadline = time.monotonic() + self.run_timeout_s
        try:
            while not self.done() and time.monotonic() < deadline:
                # a subscription sent right after the advertisement can reach the server before it knows the
                # channel ("unknown channel"): subscribe again when nothing came for a while
                for topic, t in list(since.items()):
                    if not self.messages.get(topic) and time.monotonic() - t > 3.0:
                        old = [i for i, tp in subs.items() if tp == topic]
                        for i in old:
                            del subs[i]
                        await conn.write_message(json.dumps({"op": "unsubscribe", "subscriptionIds": old}))
                        subs[next_id] = topic
                        await conn.write_message(json.dumps({"op": "subscribe", "subscriptions": [
                            {"id": next_id, "channelId": self.channels[topic]["id"]}]}))
                        next_id += 1
                        since[topic] = time.monotonic()
                try:
                    frame = await asyncio.wait_for(conn.read_message(), timeout=1.0)
                except asyncio.TimeoutError:
                    continue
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
                            if ch["id"] == channel_id and not self.messages.get(topic):
                                await asyncio.sleep(0.05)
                                subs[next_id] = topic
                                await conn.write_message(json.dumps({"op": "subscribe", "subscriptions": [
                                    {"id": next_id, "channelId": channel_id}]}))
                                next_id += 1
                                since[topic] = time.monotonic()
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
                    if self.all:
                        continue
                    sub_id, log_time = struct.unpack_from("<IQ", frame, 1)
                    topic = subs.get(sub_id)
                    if topic is not None and len(self.messages[topic]) < self.want:
                        self.messages[topic].append((log_time, bytes(frame[13:])))
        finally:
            conn.close()
