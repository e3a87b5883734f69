# One-bogie test rig: half the car body on one bogie, a vertical multi-sine under
# all four driving tyres (in phase), for verification against the analytic
# two-degree-of-freedom transmissibility.
format: monorail-case/1
name: rig_one_bogie
description: one bogie under half a car body, harmonic vertical input at the driving tyres
vehicle: chongqing-l2
overrides:
  bogie.count: 1
  car_body.mass: 11500.0
  car_body.inertia: [17500.0, 240000.0, 230000.0]
  sensors:
    carbody_front: [0.0, 0.0, 1.13]
    bogie_front: [0.0, 0.0, 0.3]
track:
  shaker:
    frequencies_hz: [1.0, 2.0, 5.6, 10.0, 20.0]
    amplitude_mm: 0.2
run:
  speeds_kmh: [60]
  duration_s: 20.0
  run_in_s: 10.0
  sample_rate_hz: 200.0
solver:
  step_s: 0.002
  spectral_radius: 0.9
