# The study's baseline simulation: Chongqing straddle monorail car over the
# "modified FRA class 6" track (wavelengths 0.5-10 m), round wheels.
format: monorail-case/1
name: chongqing_baseline
description: Chongqing monorail over the modified FRA class-6 track, no wheel out-of-round
vehicle: chongqing-l2
track:
  class: 6
  wavelength_band_m: [0.5, 10.0]
  scale: 1.0
  seed: 1
run:
  speeds_kmh: [40, 50, 60, 70]
  duration_s: 30.0
  run_in_s: 6.0
  sample_rate_hz: 200.0
solver:
  step_s: 0.002
  spectral_radius: 0.9
