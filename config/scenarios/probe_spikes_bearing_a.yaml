# A probe fault on a healthy test_rig: spikes of +-60 um (5 per second on average) on
# bearing A's x probe from 15 s to 35 s, as a loose connector gives.
name: probe_spikes_bearing_a
description: >-
  Run up at 200 r/min/s to 1500 r/min (rub bar retracted to 10 mm); bearing_a_x spiking
  (+-60 um, 5 /s) from 15 s to 35 s; 10 s more healthy.
steps:
  - at_s: 0.0
    set: {speed_rpm: 1500.0, speed_ramp_rpm_per_s: 200.0, rub_clearance: 10.0e-3}
  - at_s: 15.0
    set: {probe_fault_channel: 1, probe_fault_kind: 3, probe_spike_um: 60.0, probe_spike_rate_hz: 5.0}
  - at_s: 35.0
    set: {probe_fault_kind: 0}
end_s: 45.0
