# The Chongqing car through a left curve of 300 m radius with 6 % superelevation, entered
# from a straight over a 40 m clothoid transition, over the modified FRA class-6 track.
# The balance speed of the curve is sqrt(g tan(phi) R) = 47.9 km/h: 40 km/h runs below it,
# 50 km/h near it, 60 and 70 km/h above it. Each record (30 s after a 6 s run-in) holds the
# transition and at least 14 s of the steady curve at every speed.
format: monorail-case/1
name: chongqing_curve
description: Chongqing monorail through a 300 m left curve (superelevation 0.06) after a 40 m transition
vehicle: chongqing-l2
track:
  class: 6
  wavelength_band_m: [0.5, 10.0]
  scale: 1.0
  seed: 1
  start_position_m: 0.0
  route:
    - {type: straight, length_m: 150.0}
    - {type: transition, length_m: 40.0}
    - {type: curve, length_m: 1000.0, radius_m: 300.0, superelevation: 0.06}
run:
  speeds_kmh: [40, 50, 60, 70]
  duration_s: 30.0
  run_in_s: 6.0
  sample_rate_hz: 200.0
solver:
  step_s: 0.002
  spectral_radius: 0.9
