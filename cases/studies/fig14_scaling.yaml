# Fig. 14 of the wheel out-of-round study: sensitivity of the car-body vibration to
# the car-body mass, the bogie mass and the air-spring vertical stiffness. Each is
# scaled by 0.2 ... 2.0 alone (the others at their nominal value), at 40-70 km/h,
# on the main case (6 mm eccentricity on every driving tyre, FRA class-6 track).
# 3 keys x 10 factors x 4 speeds = 120 tasks; the three factor-1.0 variants are the
# base case and share their tasks, so 112 are computed.
#
#   monorail-exu study cases/studies/fig14_scaling.yaml          # all cores
#   monorail-exu study cases/studies/fig14_scaling.yaml --workers 2
#
# Results: results/fig14_scaling/study.csv and plots/ (metric vs factor, one line
# per speed). Interrupted? Run the same command again: finished tasks are kept.
format: monorail-study/1
name: fig14_scaling
description: >-
  Fig. 14: car-body mass, bogie mass and air-spring vertical stiffness scaled 0.2-2.0
  one at a time, 40-70 km/h, 6 mm wheel eccentricity (cases/chongqing_oor.yaml)
base: ../chongqing_oor.yaml
mode: time
speeds_kmh: [40, 50, 60, 70]
one_at_a_time:
  scale.car_body.mass: [0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0]
  scale.bogie.mass: [0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0]
  scale.air_spring.vertical_stiffness: [0.2, 0.4, 0.6, 0.8, 1.0, 1.2, 1.4, 1.6, 1.8, 2.0]
