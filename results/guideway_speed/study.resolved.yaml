format: monorail-study/1
name: guideway_speed
description: Dynamic amplification, deck accelerations and ride against speed, 20-80
  km/h, on a rigid beam and on simply supported 16, 22 and 30 m spans of the Chongqing
  PC section
base: ../chongqing_guideway.yaml
mode: time
changes:
  run.duration_s: 20.0
  run.run_in_s: 4.0
speeds_kmh:
- 20.0
- 22.5
- 25.0
- 27.5
- 30.0
- 32.5
- 35.0
- 37.5
- 40.0
- 42.5
- 45.0
- 47.5
- 50.0
- 52.5
- 55.0
- 57.5
- 60.0
- 62.5
- 65.0
- 67.5
- 70.0
- 72.5
- 75.0
- 77.5
- 80.0
one_at_a_time:
  track.guideway:
  - null
  - span_m: 16.0
    section: chongqing-pc-22m
    support: simply_supported
    damping_ratio: 0.02
    modes_up_to_hz: 50.0
  - span_m: 22.0
    section: chongqing-pc-22m
    support: simply_supported
    damping_ratio: 0.02
    modes_up_to_hz: 50.0
  - span_m: 30.0
    section: chongqing-pc-22m
    support: simply_supported
    damping_ratio: 0.02
    modes_up_to_hz: 50.0
grid: {}
figures:
- guideway_speed
package_version: 0.3.0
provenance:
  toolkit: monorail-exu
  version: 0.3.0
  exudyn: 1.13.6
  numba: 0.68.1
  git_commit: 12d21c0ca57bbf25d5b2eeed7476ffa04f88091e
  date: '2026-12-22T13:40:09Z'
base_case_file: cases/studies/../chongqing_guideway.yaml
tasks: 100
unique_tasks: 100
variants:
- label: track.guideway=null
  group: track.guideway
  changes:
    run.duration_s: 20.0
    run.run_in_s: 4.0
    track.guideway: null
  parameters:
    track.guideway: null
- label: track.guideway={"span_m":16.0,"section":"chongqing-pc-22m","support":"simply_supported","damping_ratio":0.02,"modes_up_to_hz":50.0}
  group: track.guideway
  changes:
    run.duration_s: 20.0
    run.run_in_s: 4.0
    track.guideway:
      span_m: 16.0
      section: chongqing-pc-22m
      support: simply_supported
      damping_ratio: 0.02
      modes_up_to_hz: 50.0
  parameters:
    track.guideway:
      span_m: 16.0
      spans_m: null
      first_pier_m: 0.0
      support: simply_supported
      continuous_spans: null
      section: chongqing-pc-22m
      mass_per_m: null
      vertical_bending_stiffness: null
      lateral_bending_stiffness: null
      torsional_stiffness: null
      torsional_inertia_per_m: null
      shear_centre_depth: null
      damping_ratio: 0.02
      modes_up_to_hz: 50.0
      piers: null
      joints: null
- label: track.guideway={"span_m":22.0,"section":"chongqing-pc-22m","support":"simply_supported","damping_ratio":0.02,"modes_up_to_hz":50.0}
  group: track.guideway
  changes:
    run.duration_s: 20.0
    run.run_in_s: 4.0
    track.guideway:
      span_m: 22.0
      section: chongqing-pc-22m
      support: simply_supported
      damping_ratio: 0.02
      modes_up_to_hz: 50.0
  parameters:
    track.guideway:
      span_m: 22.0
      spans_m: null
      first_pier_m: 0.0
      support: simply_supported
      continuous_spans: null
      section: chongqing-pc-22m
      mass_per_m: null
      vertical_bending_stiffness: null
      lateral_bending_stiffness: null
      torsional_stiffness: null
      torsional_inertia_per_m: null
      shear_centre_depth: null
      damping_ratio: 0.02
      modes_up_to_hz: 50.0
      piers: null
      joints: null
- label: track.guideway={"span_m":30.0,"section":"chongqing-pc-22m","support":"simply_supported","damping_ratio":0.02,"modes_up_to_hz":50.0}
  group: track.guideway
  changes:
    run.duration_s: 20.0
    run.run_in_s: 4.0
    track.guideway:
      span_m: 30.0
      section: chongqing-pc-22m
      support: simply_supported
      damping_ratio: 0.02
      modes_up_to_hz: 50.0
  parameters:
    track.guideway:
      span_m: 30.0
      spans_m: null
      first_pier_m: 0.0
      support: simply_supported
      continuous_spans: null
      section: chongqing-pc-22m
      mass_per_m: null
      vertical_bending_stiffness: null
      lateral_bending_stiffness: null
      torsional_stiffness: null
      torsional_inertia_per_m: null
      shear_centre_depth: null
      damping_ratio: 0.02
      modes_up_to_hz: 50.0
      piers: null
      joints: null
base_case:
  format: monorail-case/1
  name: chongqing_guideway
  description: Chongqing monorail on 22 m simply supported PC spans, modified FRA
    class-6 track, 6 mm wheel eccentricity
  vehicle: chongqing-l2
  overrides: {}
  scale: {}
  track:
    class: 6
    wavelength_band_m:
    - 0.5
    - 10.0
    scale: 1.0
    seed: 1
    vertical: true
    cross_level: false
    alignment: true
    width_variation: false
    profile_csv: null
    start_position_m: -20.0
    shaker: null
    beam_span: null
    local_defects: []
    route: []
    guideway:
      span_m: 22.0
      spans_m: null
      first_pier_m: 0.0
      support: simply_supported
      continuous_spans: null
      section: chongqing-pc-22m
      mass_per_m: null
      vertical_bending_stiffness: null
      lateral_bending_stiffness: null
      torsional_stiffness: null
      torsional_inertia_per_m: null
      shear_centre_depth: null
      damping_ratio: 0.02
      modes_up_to_hz: 50.0
      piers: null
      joints: null
  wheels:
    method: equivalent_irregularity
    seed: 0
    out_of_round:
    - tyres: all
      order: 1
      amplitude_mm: 6.0
      phase: in_phase
      phase_offset: null
    radius_offset_mm: {}
  run:
    speeds_kmh:
    - 40.0
    - 50.0
    - 60.0
    - 70.0
    jerk_limit_m_s3: 1.0
    duration_s: 30.0
    sample_rate_hz: 200.0
    run_in_s: 6.0
  solver:
    step_s: 0.002
    spectral_radius: 0.9
    newton: modified
    newton_tolerance: 1.0e-06
  output:
    plots: true
    forces: true
    format: csv
  resolved_vehicle:
    name: chongqing-l2
    description: ''
    gravity: 9.81
    speed_range_kmh:
    - 20.0
    - 80.0
    min_curve_radius_m: 100.0
    car_body:
      mass: 23000.0
      inertia:
      - 35000.0
      - 480000.0
      - 460000.0
      cog_height: 1.6
      length: 15.5
      floor_height: 1.13
      bending:
        enabled: false
        frequency_hz: 9.0
        damping_ratio: 0.02
        modal_mass: null
    bogie:
      count: 2
      spacing: 9.6
      mass: 5500.0
      inertia:
      - 3000.0
      - 4200.0
      - 4500.0
      cog_height: 0.3
    sensors:
      carbody_front:
      - 4.8
      - 0.0
      - 1.13
      carbody_rear:
      - -4.8
      - 0.0
      - 1.13
      carbody_centre:
      - 0.0
      - 0.0
      - 1.13
      bogie_front:
      - 4.8
      - 0.0
      - 0.3
      bogie_rear:
      - -4.8
      - 0.0
      - 0.3
    air_spring:
      model: kelvin_voigt
      reservoir:
        stiffness_ratio: 2.0
        max_loss_frequency_hz: 1.5
      per_bogie: 2
      lateral_spacing: 1.6
      height: 1.0
      vertical_stiffness: 400000.0
      lateral_stiffness: 150000.0
      longitudinal_stiffness: 150000.0
      vertical_damping: 20000.0
      lateral_damping: 30000.0
      longitudinal_damping: 0.0
    traction_link:
      height: 0.6
      longitudinal_stiffness: 2000000.0
      longitudinal_damping: 20000.0
    driving_tyre:
      radius: 0.503
      cornering_stiffness: 250000.0
      friction:
      - 0.6
      - 0.8
      relaxation_length: 0.0
      low_speed_relaxation_length: 0.25
      per_bogie: 4
      wheelbase: 1.5
      lateral_spacing: 0.4
      vertical_stiffness: 1408530.0
      vertical_damping: 6000.0
      spin_inertia: 25.0
      slip_stiffness: 300000.0
      effective_radius_gain: 1.0
      independent_wheels: false
    guide_tyre:
      radius: 0.37
      cornering_stiffness: 50000.0
      friction:
      - 0.6
      - 0.8
      relaxation_length: 0.0
      low_speed_relaxation_length: 0.25
      depth: 0.25
      radial_stiffness: 1000000.0
      radial_damping: 2000.0
      preload: 12000.0
      per_bogie: 4
      wheelbase: 2.5
    stabilizing_tyre:
      radius: 0.37
      cornering_stiffness: 50000.0
      friction:
      - 0.6
      - 0.8
      relaxation_length: 0.0
      low_speed_relaxation_length: 0.25
      depth: 1.2
      radial_stiffness: 1000000.0
      radial_damping: 2000.0
      preload: 12000.0
      per_bogie: 2
    track_beam:
      width: 0.85
      height: 1.5
      span: 22.0
    running_resistance:
      rolling_coefficient: 0.01
      drag_area: 8.0
      air_density: 1.2
    mean_position_restraint_hz: 0.005
