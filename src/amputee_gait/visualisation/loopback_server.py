"""Meshcat's server (ZMQ commands in, WebSocket + static viewer files out), on 127.0.0.1 only.

``meshcat.servers.zmqserver.ZMQWebSocketBridge`` binds its ZMQ socket to the
``host`` it is given, but starts its web server with ``app.listen(port)``,
which Tornado binds to every interface: anyone on the network could watch, or
inject scene commands into, the viewer. Neither ``meshcat-server`` nor the
bridge has an option for the web server's address, so the bridge is subclassed
here with an application whose ``listen`` always binds the loopback address.

Run as ``python -m amputee_gait.visualisation.loopback_server [PARENT_PID]``;
like ``meshcat-server`` it prints ``zmq_url=...`` and ``web_url=...`` and
serves until it is terminated, or until PARENT_PID (the process that started
it) dies.
"""

from __future__ import annotations

import os
import signal
import sys

import tornado.web
from meshcat.servers import zmqserver

from .process_lifetime import die_with_parent

LOOPBACK = "127.0.0.1"


class LoopbackApplication(tornado.web.Application):
    """A Tornado application that listens on 127.0.0.1 whatever address it is asked for."""

    def listen(self, port: int, address: str | None = None, **kwargs):
        return super().listen(port, address=LOOPBACK, **kwargs)


class LoopbackBridge(zmqserver.ZMQWebSocketBridge):
    """Meshcat's ZMQ/WebSocket bridge with both of its sockets on 127.0.0.1."""

    def __init__(self, zmq_url: str | None = None, port: int | None = None):
        super().__init__(zmq_url=zmq_url, host=LOOPBACK, port=port)

    def make_app(self) -> tornado.web.Application:
        # The routes of ZMQWebSocketBridge.make_app, served by a LoopbackApplication.
        return LoopbackApplication(
            [
                (
                    r"/static/(.*)",
                    zmqserver.StaticFileHandlerNoCache,
                    {"path": zmqserver.VIEWER_ROOT, "default_filename": zmqserver.VIEWER_HTML},
                ),
                (r"/", zmqserver.WebSocketHandler, {"bridge": self}),
            ]
        )


def main(argv: list[str]) -> None:
    # SIGTERM's default action ends the process, and the kernel then closes its sockets.
    if argv and die_with_parent(signal.SIGTERM) and os.getppid() != int(argv[0]):
        return  # the parent died before the kernel was asked to tell us
    bridge = LoopbackBridge()
    print(f"zmq_url={bridge.zmq_url}", flush=True)
    print(f"web_url={bridge.web_url}", flush=True)
    bridge.run()


if __name__ == "__main__":
    main(sys.argv[1:])
