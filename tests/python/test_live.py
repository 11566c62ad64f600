"""``--live``: the run's messages served over the Foxglove WebSocket server.

A bare WebSocket client (the standard library's sockets) connects as Foxglove
would, with the ``foxglove.sdk.v1`` subprotocol, and reads what the server
advertises while a short run goes on.
"""

from __future__ import annotations

import base64
import json
import math
import os
import socket
import struct
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

from helpers import STAND
from wbc.sim import run_experiment
from wbc.sim.closed_loop import StepInfo
from wbc.sim.foxglove_log import RATE
from wbc.sim.live import LiveServer

TOPICS = {"/tf", "/scene", "/robot_description", "/com", "/zmp", "/margins"}


def connect(port: int) -> tuple[socket.socket, bytes]:
    """A WebSocket connection to the server; returns the socket and bytes read past the
    handshake."""
    s = socket.create_connection(("127.0.0.1", port), timeout=10)
    key = base64.b64encode(os.urandom(16)).decode()
    s.sendall(
        (
            "GET / HTTP/1.1\r\nHost: localhost\r\nUpgrade: websocket\r\nConnection: Upgrade\r\n"
            f"Sec-WebSocket-Key: {key}\r\nSec-WebSocket-Version: 13\r\n"
            "Sec-WebSocket-Protocol: foxglove.sdk.v1\r\n\r\n"
        ).encode()
    )
    data = b""
    while b"\r\n\r\n" not in data:
        data += s.recv(4096)
    head, _, rest = data.partition(b"\r\n\r\n")
    assert head.startswith(b"HTTP/1.1 101"), head
    return s, rest


def text_frames(s: socket.socket, buf: bytes) -> Iterator[dict]:
    """The server's text frames (unmasked, as servers send), as JSON."""
    while True:
        while len(buf) < 2:
            buf += s.recv(65536)
        opcode, n, offset = buf[0] & 0x0F, buf[1] & 0x7F, 2
        if n == 126:
            n, offset = struct.unpack(">H", buf[2:4])[0], 4
        elif n == 127:
            n, offset = struct.unpack(">Q", buf[2:10])[0], 10
        while len(buf) < offset + n:
            buf += s.recv(65536)
        payload, buf = buf[offset : offset + n], buf[offset + n :]
        if opcode == 1:
            yield json.loads(payload)


def test_a_run_is_served_while_it_goes_on(tmp_path: Path) -> None:
    live = LiveServer(port=0)
    try:
        sock, rest = connect(live.port)
        run_experiment(
            STAND, True, tmp_path, duration=0.3, settle=0.2, video=False, progress=False, live=live
        )
        advertised: dict[str, dict] = {}
        frames = text_frames(sock, rest)
        assert next(frames)["op"] == "serverInfo"
        while set(advertised) != TOPICS:
            message = next(frames)
            assert message["op"] == "advertise", message
            advertised.update({c["topic"]: c for c in message["channels"]})
        sock.close()
    finally:
        live.stop()
    assert advertised["/tf"]["schemaName"] == "foxglove.FrameTransforms"
    assert advertised["/scene"]["schemaName"] == "foxglove.SceneUpdate"
    assert advertised["/tf"]["encoding"] == "protobuf"
    assert advertised["/com"]["encoding"] == "json"
    frames_sent = math.ceil(0.5 * RATE)
    assert live.sent == {
        "/tf": frames_sent,
        "/scene": frames_sent,
        "/com": frames_sent,
        "/zmp": frames_sent,
        "/margins": frames_sent,
        "/robot_description": 1,
    }


def test_wbc_sim_live_on_a_busy_port_exits_4(tmp_path: Path) -> None:
    with socket.socket() as busy:
        busy.bind(("127.0.0.1", 0))
        busy.listen()
        port = busy.getsockname()[1]
        r = subprocess.run(
            [str(Path(sys.executable).with_name("wbc-sim")), "stability", "--live", str(port)],
            check=False,
            cwd=tmp_path,
            capture_output=True,
            text=True,
            timeout=120,
        )
    assert r.returncode == 4, r.stderr
    (line,) = r.stderr.splitlines()
    assert line.startswith(f"wbc-sim: --live: cannot serve on port {port}: "), line
    assert not (tmp_path / "wbc-sim-out").exists()


def test_the_robot_is_sent_again_to_a_client_that_subscribes(tmp_path: Path) -> None:
    # G1 has meshes: its description and meshes go at the run's start, then again
    # only when a client subscribes to them (here in the middle of the run).
    live = LiveServer(port=0)

    class Channel:
        topic = "/robot_meshes"

    def subscribe(info: StepInfo) -> None:
        if info.step == 150:
            live._listener.on_subscribe(None, Channel())

    try:
        run_experiment(
            "stand",
            "on",
            tmp_path,
            robot="g1",
            duration=0.2,
            settle=0.1,
            video=False,
            progress=False,
            live=live,
            hook=subscribe,
            plots=False,
        )
    finally:
        live.stop()
    assert live.sent["/robot_meshes"] == 2 and live.sent["/robot_description"] == 1
    assert not live.subscribed("/robot_meshes")


def send_text(s: socket.socket, message: dict) -> None:
    """One masked text frame, as a client sends."""
    payload = json.dumps(message).encode()
    mask = os.urandom(4)
    n = len(payload)
    head = bytes([0x81, 0x80 | n]) if n < 126 else bytes([0x81, 0x80 | 126]) + struct.pack(">H", n)
    s.sendall(head + mask + bytes(b ^ mask[i % 4] for i, b in enumerate(payload)))


def test_a_client_subscribing_is_noted_by_topic() -> None:
    # The SDK calls the server's listener when a real client subscribes: the topic is
    # then due again (once).
    live = LiveServer(port=0)
    try:
        live.send_json("/robot_description", {"data": "<robot/>"}, 0)
        sock, rest = connect(live.port)
        frames = text_frames(sock, rest)
        assert next(frames)["op"] == "serverInfo"
        message = next(frames)
        assert message["op"] == "advertise"
        (channel,) = [c for c in message["channels"] if c["topic"] == "/robot_description"]
        send_text(
            sock, {"op": "subscribe", "subscriptions": [{"id": 1, "channelId": channel["id"]}]}
        )
        deadline = time.monotonic() + 10
        while "/robot_description" not in live._wanted and time.monotonic() < deadline:
            time.sleep(0.01)
        assert live.subscribed("/robot_description")
        assert not live.subscribed("/robot_description")
        sock.close()
    finally:
        live.stop()
