# Parameters of the rotor_diagnostics node (rotor_diagnostics/node.py has every parameter,
# its unit and range; `ros2 param describe /rotor_diagnostics NAME` shows them live).
# Defaults for config/test_rig.yaml, the rig the launch file starts by default.
# `/**/rotor_diagnostics` reaches the node in any namespace (ros2 launch ... namespace:=rig2).
/**/rotor_diagnostics:
  ros__parameters:
    monitored_station: disk_c       # first bending mode: the whirl/whip line stands highest at the disks
    window_revolutions: 32          # order resolution 1/32: tells 0.46X from 0.5X
    update_period_s: 0.5            # one assessment per 0.5 s of sim time
    keyphasor_timeout_s: 1.0        # STALE after 1 s without keyphasor (or data)
    # test_rig's first bending mode on the oil film (config/test_rig.yaml). With it set, oil
    # whip is recognised at constant speed; 0 would learn it from a run-up's 1X Bode plot.
    first_natural_hz: 31.0
    learn_first_natural: true
    rub_clearance_um: 0.0           # unknown: the rub bar is movable (2 mm retracted, 0.05 mm tightened)
    alert_um: 0.0                   # 0 and 0: ISO 7919-3 zones at the bearings
    danger_um: 0.0
    debounce_windows: 3
    history_s: 10.0                 # sub-synchronous trend: short, so a run-up's whirl soon ages out
    spectrum_max_hz: 1000.0
    classifier: ""                  # "module:name" of your own classifier; empty = shipped rules
    rules:                          # the shipped rules' thresholds (rules.<name>); see classifier.py
      whirl_ratio_min: 0.38
      whirl_ratio_max: 0.5
      whip_max_ratio: 0.48
      whip_fn_tolerance: 0.12
      whip_min_speed_factor: 1.8
      whip_half_x_margin: 0.02
      subsync_min_um: 3.0
      rub_stations: [disk_c]          # test_rig has its rub bar at disk 2 only
