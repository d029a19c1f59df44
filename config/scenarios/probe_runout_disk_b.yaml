# Mechanical/electrical runout on disk 1's x probe (15 um 1X zero-to-peak, with 2X and 3X),
# present from rest: the slow-roll part of a run-up lets the monitor learn the slow-roll
# vector and subtract it at speed.
name: probe_runout_disk_b
description: >-
  disk_b_x with 15 um of runout from the start; run up from rest at 50 r/min/s to
  1500 r/min (rub bar retracted to 10 mm), 15 s at 1500 r/min.
steps:
  - at_s: 0.0
    set: {speed_rpm: 1500.0, speed_ramp_rpm_per_s: 50.0, rub_clearance: 10.0e-3,
          probe_fault_channel: 3, probe_fault_kind: 5, probe_runout_um: 15.0}
end_s: 45.0
