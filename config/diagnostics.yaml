# Parameters of the rotor_diagnostics node for config/test_rig.yaml, the rig the launch file
# starts by default. The node's defaults are the tuned values (the shipped rules as scored on
# config/fault_matrix.yaml; `ros2 param describe /rotor_diagnostics NAME` shows each one with
# its unit and range, docs/interfaces.md lists them all): this file sets only what is
# specific to test_rig. `/**/rotor_diagnostics` reaches the node in any namespace
# (ros2 launch ... namespace:=rig2).
/**/rotor_diagnostics:
  ros__parameters:
    # test_rig's first bending mode on the oil film: oil whip locks at 30.7-31.6 Hz at
    # 4000-4500 r/min (config/test_rig.yaml). With it set, whip is recognised at constant
    # speed; 0 would learn it from a run-up's 1X Bode plot.
    first_natural_hz: 31.0
    # rub_clearance_um is left unknown (0): the rub bar is movable and an accidental rub has
    # no known gap; the rules find rub from the signals alone.
    rules:
      rub_stations: [disk_c]        # test_rig has its rub bar at disk 2 only
