"""Shared test support: paths, DDS isolation, process control, the ROS test client, bags.

Every test imports from here (``from support.processes import ...``), never from another
test file. The root ``test/conftest.py`` puts ``test/`` on ``sys.path``, calls
:func:`support.dds.isolate` before anything imports rclpy, and exposes the fixtures
``spawn_process`` and ``ros_client``.

- :mod:`support.paths`: the repository root and its shipped folders;
- :mod:`support.dds`: a random ``ROS_DOMAIN_ID`` per session, localhost-only discovery;
- :mod:`support.processes`: start executables in their own session (``setsid``), stop
  them by signalling the process group, collect their output;
- :mod:`support.ros_client`: :class:`~support.ros_client.RosTestClient`, one in-test
  rclpy node (own context and executor) that subscribes, publishes, waits and calls
  services;
- :mod:`support.bags`: small bags of synthetic probe blocks, a ``ros2 bag record``-style
  bag, and the helpers that damage them.

Only :mod:`support.ros_client` imports rclpy, and only :mod:`support.bags` imports
rosbags, so the fast unit tests load neither unless they ask.
"""
