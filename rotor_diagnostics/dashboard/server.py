"""The Bokeh server of the dashboard: one application at `/`, BokehJS served by itself.

The machines are offline, so nothing may come from a CDN: BokehJS ships inside the bokeh
wheel and this server serves it from its own `/static/` route (Bokeh's "server" resources,
forced here whatever `BOKEH_RESOURCES` says). Websocket connections are accepted only from
pages served by this address and port (Bokeh's origin check).
"""

from __future__ import annotations

import os
from typing import Callable, Sequence

from bokeh.application import Application
from bokeh.application.handlers.function import FunctionHandler
from bokeh.document import Document
from bokeh.server.server import Server
from tornado.ioloop import IOLoop

from rotor_diagnostics.dashboard.controls import AccessPolicy, is_loopback

DEFAULT_PORT = 5006


def page_url(address: str, port: int, token: str | None = None) -> str:
    """The URL a browser opens (with the token when one is set)."""
    host = f"[{address}]" if ":" in address else address
    return f"http://{host}:{port}/" + (f"?token={token}" if token else "")


def allowed_origins(address: str, port: int, extra: Sequence[str] = ()) -> list[str]:
    """host:port pairs whose pages may open the websocket."""
    hosts = {address}
    if is_loopback(address):
        hosts |= {"localhost", "127.0.0.1"}
    return sorted(f"{h}:{port}" for h in hosts) + list(extra)


def make_server(make_page: Callable[[Document], None], policy: AccessPolicy, port: int,
                io_loop: IOLoop, extra_origins: Sequence[str] = ()) -> Server:
    """A started Bokeh server for `make_page` on the policy's address (checked first).

    Raises:
        AccessError: the address needs a token and none was given.
        OSError: the port cannot be bound.
    """
    policy.check()
    os.environ["BOKEH_RESOURCES"] = "server"  # BokehJS from this server, never a CDN
    app = Application(FunctionHandler(make_page))
    server = Server({"/": app}, io_loop=io_loop, address=policy.address, port=port,
                    allow_websocket_origin=allowed_origins(policy.address, port, extra_origins),
                    num_procs=1, check_unused_sessions_milliseconds=1000,
                    unused_session_lifetime_milliseconds=3000)
    server.start()
    return server
