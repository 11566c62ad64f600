"""Watching a run live in Foxglove (``wbc-sim ... --live``): the Foxglove WebSocket server.

:class:`LiveServer` starts the Foxglove SDK's WebSocket server; the run's
:class:`wbc.sim.foxglove_log.FoxgloveLog` hands it every 3D message it writes
to the log (``/tf``, ``/scene``; ``/robot_description`` and a robot's
``/robot_meshes`` at a run's start and again whenever a client subscribes to them),
and the CoM, ZMP and margins as JSON with the log's field names, at the same rate. In Foxglove: Open connection, Foxglove
WebSocket, ``ws://localhost:8765``, then the layout ``docs/foxglove-layout.json``.
"""

from __future__ import annotations

from typing import Any

PORT = 8765
"""The Foxglove WebSocket port."""


class LiveServer:
    """The Foxglove WebSocket server of one ``wbc-sim`` invocation.

    Args:
        port: TCP port (0 picks a free one, see :attr:`port`).
        host: interface to listen on.
    """

    def __init__(self, port: int = PORT, host: str = "127.0.0.1") -> None:
        import foxglove

        self._foxglove = foxglove
        wanted: set[str] = set()
        self._wanted = wanted

        class Subscriptions(foxglove.websocket.ServerListener):  # type: ignore[misc]
            """Notes the topics clients subscribe to (on the server's thread)."""

            def on_subscribe(self, client: Any, channel: Any) -> None:
                wanted.add(str(channel.topic))

        self._listener = Subscriptions()
        self._server = foxglove.start_server(
            name="wbc-sim", host=host, port=port, server_listener=self._listener
        )
        self._channels: dict[str, Any] = {}
        self.sent: dict[str, int] = {}
        """Messages sent so far, by topic."""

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

    def subscribed(self, topic: str) -> bool:
        """Whether a client subscribed to ``topic`` since the last call that said so:
        the robot's description and meshes are sent once a run, then only to a
        client that asks (megabytes for a robot with meshes)."""
        if topic in self._wanted:
            self._wanted.discard(topic)
            return True
        return False

    def stop(self) -> None:
        """Stop the server."""
        self._server.stop()
