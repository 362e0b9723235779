# SPDX-License-Identifier: BSD-3-Clause
"""meshcat's web server in tools/view's own process: the scene tree, the page and its websocket
from meshcat-python (ZMQWebSocketBridge), without the ZMQ socket that meshcat puts between a
program and its server. The viewer hands meshcat commands (SetObject, SetTransform, ...) to
send(); the bridge keeps the tree (a page that connects later gets the whole scene) and forwards
each command to the connected pages.

Ports: the page and the websocket share one TCP port on 127.0.0.1; port 0 lets the kernel pick a
free one, so that any number of viewers (and tests) run at once. Without a port nothing listens:
the scene is only exported (static_html).
"""

import tornado.httpserver
import tornado.ioloop
import tornado.netutil
import umsgpack
from meshcat.servers.tree import SceneTree
from meshcat.servers.zmqserver import ZMQWebSocketBridge

from dmpfield_tools.view.scene import Command


class _Reply:
    """Stands for the bridge's ZMQ reply socket: keeps the last reply (the static HTML)."""

    def __init__(self) -> None:
        self.last = b""

    def send(self, data: bytes) -> None:
        self.last = data


class SceneServer(ZMQWebSocketBridge):
    """One meshcat scene, served on http://127.0.0.1:PORT/static/ when `port` is not None."""

    def __init__(self, port: int | None = None, host: str = "127.0.0.1") -> None:
        # The bridge's own constructor binds a ZMQ socket and searches ports from 7000 up: this
        # sets up the same members for in-process use instead.
        self.host = host
        self.websocket_pool = set()
        self.tree = SceneTree()
        self.zmq_socket = _Reply()
        self.ioloop = tornado.ioloop.IOLoop.current()
        self.app = self.make_app()
        self.port = None
        self.web_url = None
        if port is not None:
            sockets = tornado.netutil.bind_sockets(port, host)
            self._http = tornado.httpserver.HTTPServer(self.app)
            self._http.add_sockets(sockets)
            self.port = sockets[0].getsockname()[1]
            self.web_url = f"http://{host}:{self.port}/static/"

    def send(self, command: Command) -> None:
        """Applies a meshcat command (meshcat.commands.*) to the scene and the connected pages."""
        data = command.lower()
        self.handle_zmq(
            [data["type"].encode("utf-8"), data["path"].encode("utf-8"), umsgpack.packb(data)]
        )
        if self.zmq_socket.last != b"ok":
            raise RuntimeError(
                f"meshcat refused {data['type']} {data['path']}: {self.zmq_socket.last}"
            )

    def static_html(self) -> str:
        """The scene as one self-contained HTML page (meshcat's own export: three.js inline)."""
        self.handle_zmq([b"get_scene"])
        return self.zmq_socket.last.decode("utf-8")
