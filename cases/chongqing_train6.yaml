# A six-car train of the reference car on the main case's track, with 6 mm eccentricity on the
# driving tyres of car 3 only (method 1, in phase): which car's wheels are worn shows in that
# car's own out-of-round line; the other cars feel it only through the couplers. The couplers
# and the car spacing (15.9 m) are the vehicle file's (docs/references.md section 16).
format: monorail-case/1
name: chongqing_train6
description: Chongqing monorail, six-car train, modified FRA class-6 track, 6 mm wheel eccentricity on car 3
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
      car: 3
train:
  cars: 6
run:
  speeds_kmh: [40, 50, 60, 70]
  duration_s: 30.0
  run_in_s: 6.0
  sample_rate_hz: 200.0
solver:
  step_s: 0.002
  spectral_radius: 0.9
