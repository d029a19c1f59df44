# The keyphasor stops giving pulses for 10 s on a healthy test_rig: the monitor goes STALE
# (condition unknown) and comes back when the pulses do.
name: probe_keyphasor_lost
description: >-
  Run up at 200 r/min/s to 1500 r/min (rub bar retracted to 10 mm); no keyphasor pulse
  from 15 s to 25 s; 15 s more healthy.
steps:
  - at_s: 0.0
    set: {speed_rpm: 1500.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 10.0e-3}
  - at_s: 15.0
    set: {keyphasor_lost: 1}
  - at_s: 25.0
    set: {keyphasor_lost: 0}
end_s: 40.0
