"""The simulated rotor rig: ROS-free physics (core, analysis), tools and thin ROS adapters."""

import rotor_diagnostics  # noqa: F401  (numba's cache, keyed by the sources: rotor_diagnostics.compiled_cache)
