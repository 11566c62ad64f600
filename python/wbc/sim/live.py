"""Watching a run live in Foxglove (``wbc-sim ... --live``): the Foxglove WebSocket server.

:class:`LiveServer` starts the Foxglove SDK's WebSocket server; the run's
:class:`wbc.sim.foxglove_log.FoxgloveLog` hands it every 3D message it writes
to the log (``/tf``, ``/scene``, ``/robot_description`` once a second and a
robot's ``/robot_meshes`` once every ten, for clients that join late), and the CoM, ZMP and margins as JSON with the log's
field names, at the same rate. In Foxglove: Open connection, Foxglove
WebSocket, ``ws://localhost:8765``, then the layout ``docs/foxglove-layout.json``.
"""

from __future__ import annotations

from typing import Any

PORT = 8765
"""The Foxglove WebSocket port."""
DESCRIPTION_PERIOD = 1.0
"""Seconds of simulated time between two ``/robot_description`` messages."""
MESHES_PERIOD = 10.0
"""Seconds of simulated time between two ``/robot_meshes`` messages (megabytes each,
for a robot with mesh visuals: G1's are 14.5 MB)."""


class LiveServer:
    """The Foxglove WebSocket server of one ``wbc-sim`` invocation.

    Args:
        port: TCP port (0 picks a free one, see :attr:`port`).
        host: interface to listen on.
    """

    def __init__(self, port: int = PORT, host: str = "127.0.0.1") -> None:
        import foxglove

        self._foxglove = foxglove
        self._server = foxglove.start_server(name="wbc-sim", host=host, port=port)
        self._channels: dict[str, Any] = {}
        self.sent: dict[str, int] = {}
        """Messages sent so far, by topic."""
        self._next_description = 0.0
        self._next_meshes = 0.0

    @property
    def port(self) -> int:
        """The port the server listens on."""
        return int(self._server.port)

    def _channel(self, topic: str, schema: Any, encoding: str | None) -> Any:
        channel = self._channels.get(topic)
        if channel is None:
            channel = self._foxglove.Channel(topic, schema=schema, message_encoding=encoding)
            self._channels[topic] = channel
        return channel

    def send(self, topic: str, schema: Any, data: bytes, log_time_ns: int) -> None:
        """Publish one encoded message (protobuf, with the SDK ``schema``)."""
        self._channel(topic, schema, "protobuf").log(data, log_time=log_time_ns)
        self.sent[topic] = self.sent.get(topic, 0) + 1

    def send_json(self, topic: str, message: dict[str, Any], log_time_ns: int) -> None:
        """Publish one JSON message (schemaless)."""
        self._channel(topic, None, None).log(message, log_time=log_time_ns)
        self.sent[topic] = self.sent.get(topic, 0) + 1

    def description_due(self, t: float) -> bool:
        """Whether ``/robot_description`` is due again at simulated time ``t``."""
        if t + 1e-9 < self._next_description:
            return False
        self._next_description = t + DESCRIPTION_PERIOD
        return True

    def meshes_due(self, t: float) -> bool:
        """Whether ``/robot_meshes`` is due again at simulated time ``t``."""
        if t + 1e-9 < self._next_meshes:
            return False
        self._next_meshes = t + MESHES_PERIOD
        return True

    def stop(self) -> None:
        """Stop the server."""
        self._server.stop()
