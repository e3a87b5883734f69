# What does the bending beam do with speed? The guideway case (6 mm eccentricity on every
# driving tyre, modified FRA class-6 track) at 20-80 km/h on a rigid beam and on simply
# supported spans of 16, 22 and 30 m of the Chongqing PC section (the 22 m span's section on
# every length: first vertical bending mode 9.91, 5.24 and 2.82 Hz), every 2.5 km/h.
# 25 speeds x 4 beams = 100 tasks.
#
#   monorail-exu study cases/studies/guideway_speed.yaml --workers 2
#
# Results: results/guideway_speed/study.csv (the guideway.<key> columns of the flexible
# variants), plots/guideway_speed.png (dynamic amplification, deck accelerations and the car
# body's vertical Sperling index against speed, rigid and flexible side by side, with the
# resonance speeds v = f1 d / i of the car's two bogies, d = 9.6 m, marked) and
# plots/guideway_speed.csv (those figures per span and speed, and the resonance speeds).
format: monorail-study/1
name: guideway_speed
description: >-
  Dynamic amplification, deck accelerations and ride against speed, 20-80 km/h, on a rigid beam
  and on simply supported 16, 22 and 30 m spans of the Chongqing PC section
base: ../chongqing_guideway.yaml
mode: time
changes:
  run.duration_s: 20.0
  run.run_in_s: 4.0
speeds_kmh: [20, 22.5, 25, 27.5, 30, 32.5, 35, 37.5, 40, 42.5, 45, 47.5, 50, 52.5, 55, 57.5, 60, 62.5, 65,
             67.5, 70, 72.5, 75, 77.5, 80]
one_at_a_time:
  track.guideway:
    - null
    - {span_m: 16.0, section: chongqing-pc-22m, support: simply_supported, damping_ratio: 0.02, modes_up_to_hz: 50.0}
    - {span_m: 22.0, section: chongqing-pc-22m, support: simply_supported, damping_ratio: 0.02, modes_up_to_hz: 50.0}
    - {span_m: 30.0, section: chongqing-pc-22m, support: simply_supported, damping_ratio: 0.02, modes_up_to_hz: 50.0}
figures: [guideway_speed]
