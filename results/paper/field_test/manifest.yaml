format: monorail-measurement/1
description: 'synthetic field test: the 6 mm out-of-round model over track seed 11
  with white sensor noise (stand-in for the study''s data)'
vehicle: chongqing-l2
runs:
- file: run_40kmh.csv
  speed_kmh: 40.0
  start_position_m: 66.66666666666666
- file: run_50kmh.csv
  speed_kmh: 50.0
  start_position_m: 83.33333333333334
- file: run_60kmh.csv
  speed_kmh: 60.0
  start_position_m: 100.0
- file: run_70kmh.csv
  speed_kmh: 70.0
  start_position_m: 116.66666666666666
