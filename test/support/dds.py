"""DDS isolation: this test session's ROS participants see only each other.

:func:`isolate` runs from the root conftest at import time, before any test module imports
rclpy, so every participant the session creates (in-process or in a subprocess, which
inherits the environment) talks only to this machine and only on this session's domain.
Two sessions on one machine (two checkouts, CI jobs in parallel) then do not cross.
"""

from __future__ import annotations

import os
import random

#: Domain ids handed out (1..101: valid for every RMW, clear of the default 0).
DOMAIN_RANGE = (1, 101)


def isolate(environ: os._Environ | dict | None = None) -> int:
    """Set the session's ROS environment; returns the ``ROS_DOMAIN_ID`` in use.

    - ``ROS_DOMAIN_ID``: random per session, unless already set (CI may pin it);
    - ``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``;
    - ``RMW_IMPLEMENTATION=rmw_fastrtps_cpp`` (the one RMW the pinned wheels provide);
    - ``ROS_LOCALHOST_ONLY`` removed (deprecated in Jazzy; setting both only warns).
    """
    env = os.environ if environ is None else environ
    if "ROS_DOMAIN_ID" not in env:
        env["ROS_DOMAIN_ID"] = str(random.SystemRandom().randint(*DOMAIN_RANGE))
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = "LOCALHOST"
    env["RMW_IMPLEMENTATION"] = "rmw_fastrtps_cpp"
    env.pop("ROS_LOCALHOST_ONLY", None)
    return int(env["ROS_DOMAIN_ID"])
