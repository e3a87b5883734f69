# The study's main case: the baseline plus 6 mm eccentricity on every driving
# tyre, in phase (method 1 of the study: an equivalent irregularity under each tyre).
# 6 mm is large for this vehicle: near 60 km/h the out-of-round frequency meets the
# bogie bounce (about 5.4 Hz) and the driving tyres' load swings by about half of its
# static 41.7 kN. They keep contact; from about 14 mm at 60 km/h they lift off, and
# metrics.json then reports for how long (tyre_liftoff_s).
format: monorail-case/1
name: chongqing_oor
description: Chongqing monorail, modified FRA class-6 track, 6 mm wheel eccentricity on all driving tyres
vehicle: chongqing-l2
track:
  class: 6
  wavelength_band_m: [0.5, 10.0]
  scale: 1.0
  seed: 1
wheels:
  method: equivalent_irregularity
  out_of_round:
    - tyres: all
      order: 1
      amplitude_mm: 6.0
      phase: in_phase
run:
  speeds_kmh: [40, 50, 60, 70]
  duration_s: 30.0
  run_in_s: 6.0
  sample_rate_hz: 200.0
solver:
  step_s: 0.002
  spectral_radius: 0.9
