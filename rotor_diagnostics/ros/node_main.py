"""What every node's `main()` shares: init, spin, a one-line start-up error, a clean Ctrl-C."""

from __future__ import annotations

import sys
from typing import Callable

import rclpy
from rclpy.executors import ExternalShutdownException
from rclpy.node import Node

EXIT_STARTUP_ERROR = 2


class StartupError(Exception):
    """The node cannot start (bad configuration, parameter, scenario or classifier)."""


def run_node(make_node: Callable[[], Node], name: str, args: list[str] | None = None) -> int:
    """Spin the node `make_node()` builds until Ctrl-C.

    Returns 0, or EXIT_STARTUP_ERROR after printing `name: reason` on stderr when the node
    raises StartupError while it is built.
    """
    rclpy.init(args=args)
    node = None
    code = 0
    try:
        node = make_node()
        rclpy.spin(node)
    except StartupError as error:
        print(f"{name}: {error}", file=sys.stderr)
        code = EXIT_STARTUP_ERROR
    except (KeyboardInterrupt, ExternalShutdownException):
        pass
    finally:
        if node is not None:
            node.destroy_node()
        rclpy.try_shutdown()
    return code
