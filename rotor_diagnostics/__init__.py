"""Online condition monitoring of the rotor rig: a ROS-free signal chain and thin adapters.

    buffer → keyphasor → order_tracking → spectrum → features → classifier → pipeline

`pipeline.DiagnosticsPipeline` is the entry point shared by the `diagnostics` node, `replay`
and `evaluate`.
"""

from rotor_diagnostics.compiled_cache import use_keyed_cache

use_keyed_cache()
