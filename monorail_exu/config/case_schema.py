"""The case file's schema: one pydantic model per section, each key with its type, bounds,
default and description.

The one source of the case-file reference (:mod:`monorail_exu.config.reference` writes its
table from these models for the manual); :mod:`monorail_exu.config.case`
reads a case file through :class:`CaseModel`.
"""
from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, field_validator, model_validator

from monorail_exu.config.guideway import GuidewaySection
from monorail_exu.config.schema import Strict
from monorail_exu.files.measurement_format import MAX_TRACK_POSITION_M

#: Highest output sampling rate, Hz: twice the 51.2 kHz a vibration data acquisition
#: records at (the diagnosis simulates a data set at its own rate), 500 times the default;
#: the model (rigid bodies, point-contact tyres) describes the car to a few tens of Hz.
MAX_SAMPLE_RATE_HZ = 100_000.0
Positive = Annotated[float, Field(gt=0)]
NonNegative = Annotated[float, Field(ge=0)]


class TrackSection(Strict):
    """Track irregularity of the six beam surfaces (FRA spectra, band-limited)."""

    track_class: int = Field(
        6,
        ge=1,
        le=6,
        alias="class",
        description='FRA track class of the irregularity spectra')
    wavelength_band_m: tuple[Positive, Positive] = Field(
        (0.5, 10.0),
        description='shortest and longest wavelength, m (the study\'s "modified class 6")')
    scale: NonNegative = Field(
        1.0,
        description='amplitude factor on the spectra; 0 is a smooth beam')
    seed: int = Field(
        1,
        ge=0,
        description='random seed of the profiles (same seed, bit-identical run)')
    vertical: bool = Field(
        True,
        description='vertical profile on both running surfaces')
    cross_level: bool = Field(
        False,
        description='add a left-right height difference from its spectrum')
    alignment: bool = Field(
        True,
        description='lateral beam shift on all four guide surfaces')
    width_variation: bool = Field(
        False,
        description='add a beam width variation per level (upper, lower)')
    profile_csv: str | None = Field(
        None,
        description='measured vertical profile, CSV `position_m,elevation_m` (m); a regular file '
                    'of at most 512 MiB and 10 million lines',
        json_schema_extra={'doc_type': 'path'})
    start_position_m: float = Field(
        0.0,
        ge=-MAX_TRACK_POSITION_M,
        le=MAX_TRACK_POSITION_M,
        description='track position of the car centre at t = 0, m; at most 10,000 km either way, '
                    'a hundred times the longest straddle-monorail line (Chongqing Line 3, 67 '
                    'km), so any chainage fits and a slip such as 1e300 does not',
        json_schema_extra={'doc_type': 'float, |x| ≤ 1e7'})
    shaker: ShakerSection | None = Field(None, description="test-rig multi-sine input instead of a track")
    beam_span: BeamSpanSection | None = Field(None, description="periodic sag between piers")
    local_defects: list[LocalDefect] = Field(default_factory=list, description="localised dips")
    route: list[RouteSegment] = Field(
        default_factory=list,
        description="the beam's route in plan and its cant, from route position 0 (straight "
                    'before it and beyond its end; see **Curves**); '
                    "`track.start_position_m` is then the car centre's route position at t = 0",
        json_schema_extra={'doc_default': '`[]` (a straight beam)'})
    guideway: GuidewaySection | None = Field(
        None, description="a flexible chain of track beams under the car (`docs/guideway.md`): their modes are "
                          "integrated with the car, every tyre coupled at its own moving position; the run "
                          "then writes guideway/guideway_<v>kmh.csv and metrics.json's guideway block. The "
                          "linear path (modes, a linear study, diagnose) refuses it",
        json_schema_extra={'doc_default': 'none (a rigid beam)'})

    @field_validator("wavelength_band_m")
    @classmethod
    def _band(cls, v):
        if v[0] >= v[1]:
            raise ValueError("wavelength_band_m must be [shortest, longest] with shortest < longest")
        return v


class RouteSegment(Strict):
    """One segment of ``track.route`` (see :mod:`monorail_exu.inputs.route`)."""

    type: Literal["straight", "transition", "curve"] = Field(
        description='a transition is a clothoid: curvature and superelevation change linearly '
                    'between its neighbours (a straight and a curve, or two curves)')
    length_m: float = Field(
        description='length along the beam, m',
        json_schema_extra={'doc_type': 'float > 0'})
    radius_m: float | None = Field(
        None,
        description='curves only: radius, m, signed (positive: a curve to the left), at least the'
                    " vehicle's `min_curve_radius_m`",
        json_schema_extra={'doc_default': 'required for a curve'})
    superelevation: float | None = Field(
        None,
        description="curves only: tan of the cant angle, banked toward the curve's centre; a "
                    'curve without it has 0.0 from the moment the case is read '
                    '(`case.resolved.yaml` shows it)',
        json_schema_extra={'doc_type': 'float 0–0.15', 'doc_default': '0'})

    @model_validator(mode="after")
    def _curve_default_superelevation(self):
        if self.type == "curve" and self.superelevation is None:   # the documented default, for every consumer
            object.__setattr__(self, "superelevation", 0.0)
        return self


class ShakerSection(Strict):
    """Test-rig input: the same vertical multi-sine under every driving tyre."""

    frequencies_hz: Annotated[list[Positive], Field(min_length=1)] = Field(
        description='test-rig input instead of a track: a vertical multi-sine under all driving '
                    'tyres, Hz')
    amplitude_mm: Positive = Field(
        0.2,
        description='amplitude of each sine, mm')


class SpanHarmonic(Strict):
    """One harmonic of a span profile: ``-amplitude cos(2 pi order x / span + phase)``."""

    order: Annotated[int, Field(ge=1)] = Field(description="harmonic order k (1: the span itself)")
    amplitude_mm: NonNegative = Field(description="amplitude, mm")
    phase: float = Field(0.0, description="phase at a pier, rad (0: a trough at the pier)")


class BeamSpanSection(Strict):
    """Periodic profile of the beam between piers (vertical, both running surfaces): a creep
    sag, a joint step, a joint kink and a chosen harmonic mix (:mod:`monorail_exu.inputs.beam`)."""

    span_m: Positive = Field(
        22.0,
        description='periodic profile of the beam between piers (`inputs/beam.py`, the sum of the'
                    ' shapes below, each repeating at every pier): distance between piers, m')
    amplitude_mm: NonNegative = Field(
        2.0,
        description='creep sag at mid-span, mm (deflection shape of a simply supported beam; '
                    'harmonics falling as 1/k²)')
    joint_step_mm: float = Field(
        0.0,
        description='a step up of the running surface at every pier, mm, the surface falling by '
                    'as much along each span (a sawtooth, harmonics h/(πk)); negative: a step '
                    'down')
    joint_kink_mrad: float = Field(
        0.0,
        description='a ridge at every pier where the slope changes by this angle, mrad (two beam '
                    "ends' rotations meeting; harmonics nearly flat up to k ≈ span / joint "
                    'length); negative: a trough')
    joint_length_m: Positive = Field(
        0.5,
        description='length over which the step is spread (a sine), and of the ridge on either '
                    'side of the pier, m',
        json_schema_extra={'doc_type': 'float > 0, < span/2'})
    harmonics: list[SpanHarmonic] = Field(
        default_factory=list,
        description='a chosen harmonic mix added to the profile, each −a cos(2π k x/span + φ): '
                    '`order` k (int ≥ 1), `amplitude_mm` a (≥ 0), `phase` φ (rad, default 0: a '
                    'trough at the pier)')

    @model_validator(mode="after")
    def _joint_within_the_span(self):
        if (self.joint_step_mm or self.joint_kink_mrad) and not 2 * self.joint_length_m < self.span_m:
            raise ValueError(f"joint_length_m: {self.joint_length_m:g} m must be less than half the span "
                             f"({self.span_m:g} m)")
        return self


class LocalDefect(Strict):
    """A localised dip of the running surfaces (raised cosine)."""

    position_m: float = Field(
        description='a local dip of the running surfaces: track position of its centre, m')
    depth_mm: float = Field(
        description='its depth, mm (negative: a bump)')
    length_m: Positive = Field(
        1.0,
        description='its length, m (raised cosine)')


class WheelDefect(Strict):
    """One harmonic of wheel out-of-round on a group of driving tyres."""

    tyres: str | list[str] = Field(
        "all",
        description='`all`, `bogie_front`, `bogie_rear`, `axle_front_1` (leading axle), '
                    '`axle_front_2`, `axle_rear_1`, `axle_rear_2`, or tyre names '
                    '`driving_<front/rear>_<1/2>_<left/right>`')
    order: Annotated[int, Field(ge=1)] = Field(
        1,
        description='harmonic order n: 1 eccentricity, ≥ 2 polygon')
    amplitude_mm: NonNegative = Field(
        description='radius deviation amplitude e, mm; above 0 but below 0.02 mm warns (a value '
                    'in metres?)')
    phase: Literal["in_phase", "random", "track_fixed"] | float = Field(
        "in_phase",
        description='angular phase φ at the start, rad. `in_phase` (all 0) is the worst case for '
                    "the car body; `random` draws each tyre's phase in [0, 2π) from "
                    '`wheels.seed`; `track_fixed` is one irregularity fixed to the beam: driving '
                    'tyre i at longitudinal position x_i with rolling circumference C_i gets φ_i '
                    "= 2π n x_i / C_i + `phase_offset`, so every tyre sees the leading tyre's "
                    'input delayed by (x_lead − x_i)/v (either method; for `radius_deviation` it '
                    "is the wheel's initial angle)")
    phase_offset: float | None = Field(
        None,
        description="phase added to every tyre's track-fixed phase; only with `phase: "
                    'track_fixed` (refused otherwise)',
        json_schema_extra={'doc_default': 'none (0)'})
    car: Annotated[int, Field(ge=1)] | None = Field(
        None,
        description='the car of a train (`train.cars`) whose tyres have it, 1-based, car 1 leading; '
                    'every car when absent',
        json_schema_extra={'doc_default': 'none (every car)'})

    @field_validator("phase", mode="wrap")
    @classmethod
    def _phase_is_a_number_or_a_known_name(cls, value, handler):
        try:
            return handler(value)
        except ValueError:
            raise ValueError("expected a number (rad) or one of in_phase, random, track_fixed") from None

    @field_validator("phase_offset")
    @classmethod
    def _offset_only_with_track_fixed(cls, value, info):
        if value is not None and info.data.get("phase", "track_fixed") != "track_fixed":   # absent: phase refused
            raise ValueError("only used with phase: track_fixed")
        return value


class WheelsSection(Strict):
    """Wheel out-of-round, by either of the two methods of the study."""

    method: Literal["equivalent_irregularity", "radius_deviation"] = Field(
        "equivalent_irregularity",
        description='out-of-round as an irregularity under each tyre, z = e cos(2π n s/C + φ) '
                    "(the study's method 1), or `radius_deviation`, R(θ) = R0 + e cos(nθ + φ) "
                    "driven by the wheel's rotation angle (method 2)")
    seed: int = Field(
        0,
        ge=0,
        description='seed of `random` phases')
    out_of_round: list[WheelDefect] = Field(default_factory=list)
    radius_offset_mm: dict[str, float] = Field(
        default_factory=dict,
        description='driving tyre name → change of its radius, mm (negative: a worn tyre, which '
                    "keeps its share of the load; on its axle's one shaft both wheels turn on the"
                    " axle's free-rolling radius R_a = ΣR_i²/ΣR_i and the worn tyre scrubs "
                    'against its neighbour, a steady force pair C_slip (R_i/R_a − 1); with '
                    '`driving_tyre.independent_wheels` it rolls alone on its own smaller '
                    "circumference); on a train every car's tyre of that name, or car k's alone as "
                    '`car<k>_<tyre>`')


class RunSection(Strict):
    speeds_kmh: Annotated[list[Positive], Field(min_length=1)] | None = Field(
        None,
        description="constant speeds, km/h, one run each, within the vehicle's `speed_range_kmh`,"
                    ' each once (two speeds that name the same run file, `run_<v:g>kmh.csv`, are '
                    'refused when the case is read); give this or `run.speed_profile`',
        json_schema_extra={'doc_default': 'one of the two'})
    speed_profile: list[tuple[float, float]] | None = Field(
        None,
        description="one run at varying speed: points `[time_s, speed_kmh]` from the record's "
                    'start (first 0, strictly increasing, last ≥ 10 s), speeds from 0 (a start '
                    'from rest, a stop) up to the highest of `speed_range_kmh`; every point is '
                    'passed at its time and speed, jerk-limited between them (`run.jerk_limit_m_s3`). The run-in '
                    'is driven at the first speed, the record spans the profile (`run.duration_s`'
                    ' is its last time; a different value is refused), the tail holds the last '
                    'speed. A profile whose reading needs more acceleration than the driving '
                    "tyres' adhesion U_max·g (7.85 m/s²) is refused, naming the point. See "
                    '**Varying speed**')
    jerk_limit_m_s3: Positive = Field(
        1.0,
        description="jerk limit of the profile's reading, m/s³ (urban-rail ride-comfort practice:"
                    ' about 0.8–1.5 m/s³, `docs/references.md` §11)')
    duration_s: Annotated[float, Field(ge=10.0)] = Field(
        30.0,
        description='recorded length per speed, s; within a memory budget of 4 GiB per speed at '
                    '2.5 kB a solver step (`(run_in_s + duration_s) / solver.step_s` steps) and '
                    '1.5 kB an output sample (`duration_s × sample_rate_hz`), measured with '
                    '`benchmarks/bench_memory.py` (2.34 kB and 1.07 kB fitted): 1.72 million '
                    'steps without output, a 46 min record at the default 2 ms and 200 Hz; on a '
                    'flexible guideway (`track.guideway`) also 16 B per modal coordinate and step and '
                    '80 B per crossed span and output sample, which grow with the square of the record '
                    '(the main guideway case at 70 km/h fits about 225 s)')
    sample_rate_hz: Annotated[float, Field(ge=100, le=MAX_SAMPLE_RATE_HZ)] = Field(
        200.0,
        description='output sampling rate, Hz (anti-aliased resampling from the step rate; at '
                    'most the step rate and 100 kHz, twice the 51.2 kHz of a vibration data '
                    'acquisition, so that 1e8 is refused before anything is allocated)')
    run_in_s: NonNegative = Field(
        6.0,
        description='simulated before recording, s (inputs fade in over the first half, at most 2'
                    ' s)')

    # -- speed profile (one run at varying speed) ------------------------------------------
    @field_validator("speed_profile")
    @classmethod
    def _profile_points(cls, points):
        if points is None:
            return points
        if len(points) < 2:
            raise ValueError(f"needs at least two points [time_s, speed_kmh], got {len(points)}")
        if points[0][0] != 0:
            raise ValueError(f"the first point's time must be 0 s (the record's start), got {points[0][0]:g} s")
        for i in range(1, len(points)):
            if not points[i][0] > points[i - 1][0]:
                raise ValueError(f"times must increase: point {i} at {points[i][0]:g} s is not after "
                                 f"point {i - 1} at {points[i - 1][0]:g} s")
        for i, (_, v) in enumerate(points):
            if v < 0:
                raise ValueError(f"point {i}: speed {v:g} km/h is negative")
        if not any(v > 0 for _, v in points):
            raise ValueError("every point is at 0 km/h: the car never moves")
        if points[-1][0] < 10.0:
            raise ValueError(f"the record spans the profile: its last time {points[-1][0]:g} s is shorter than "
                             "10 s, the shortest valid measured run")
        return points

    @model_validator(mode="after")
    def _speeds_or_profile(self):
        if (self.speeds_kmh is None) == (self.speed_profile is None):
            raise ValueError("give exactly one of speeds_kmh (constant speeds) and speed_profile "
                             "(one run at varying speed)" + (", not both" if self.speeds_kmh else ""))
        if self.speed_profile is not None:
            end = float(self.speed_profile[-1][0])
            if "duration_s" in self.model_fields_set and self.duration_s != end:
                raise ValueError(f"duration_s: {self.duration_s:g} s, but the record spans the speed_profile "
                                 f"({end:g} s); leave duration_s out")
            object.__setattr__(self, "duration_s", end)
        return self

    @property
    def varying_speed(self) -> bool:
        """True when the case runs a speed profile (one run at varying speed)."""
        return self.speed_profile is not None


class SolverSection(Strict):
    step_s: Positive = Field(
        0.002,
        description='generalized-alpha time step, s; at most the sample period and 0.01 s')
    spectral_radius: Annotated[float, Field(ge=0.0, le=1.0)] = Field(
        0.9,
        description='numerical damping ρ∞')
    newton: Literal["modified", "full"] = Field(
        "modified",
        description='Newton variant (modified keeps the Jacobian: about 6× faster)')
    newton_tolerance: Positive = Field(
        1e-6,
        description="Newton's relative residual tolerance per step (Exudyn's "
                    '`newton.relativeTolerance`): the loosest for which the step-accuracy bands '
                    'hold unchanged (at 6 mm the worst band moves by 1.5e-5 percentage points '
                    "against 1e-8); 1e-8, Exudyn's own, costs about 1.25× a step and moves the "
                    "main case's accelerations by about 1e-5 of their rms. Newton also stops once"
                    ' the residual is below 100 ε M g (7.4e-9 N for the reference car: a residual'
                    ' summing forces of the order of the weight cannot be computed more '
                    "accurately than a few ε M g; Exudyn's own 1e-10 N stalled a smooth run 30 s "
                    'after a 5 mm dip)')


class OutputSection(Strict):
    plots: bool = Field(
        True,
        description='write the figures of `plots/` (spectra, time histories, tyre forces, comfort'
                    ' against speed)')
    forces: bool = Field(
        True,
        description='write tyre forces and air-spring deflections')
    format: Literal["csv", "parquet", "hdf5"] = Field(
        "csv",
        description='file format of the forces tables `forces/forces_<v>kmh.*`: `csv` (`.csv`), '
                    '`parquet` (`.parquet`, needs pyarrow: the `parquet` extra), `hdf5` (`.h5`, '
                    'needs h5py: the `hdf5` extra); the same columns in the same order; Parquet '
                    "records each column's unit in its field metadata `units`, HDF5 as one "
                    'dataset per column with the attribute `units` (N, m, s) and the order in the'
                    ' root attribute `columns` (JSON). A format whose library is missing is '
                    'refused before the run. The accelerations stay CSV: the measured-data format'
                    ' (`files/result_tables.py`)')

    @field_validator("format")
    @classmethod
    def _library_installed(cls, value: str) -> str:
        from monorail_exu.files.result_tables import library_missing

        missing = library_missing(value)
        if missing:
            raise ValueError(f"{value} needs {missing}, which is not installed (pip install 'monorail-exu[{value}]')")
        return value


class TrainCoupler(Strict):
    """The case's changes to the vehicle's ``coupler`` section (each key absent: the vehicle's value)."""

    longitudinal_stiffness: NonNegative | None = Field(
        None, description="draft gear stiffness along the train, N/m",
        json_schema_extra={'doc_default': "the vehicle's `coupler` (1e7 for the reference car)"})
    longitudinal_damping: NonNegative | None = Field(
        None, description="draft gear damping along the train, N s/m",
        json_schema_extra={'doc_default': "the vehicle's (8e4)"})
    lateral_stiffness: NonNegative | None = Field(
        None, description="lateral stiffness between the car ends, N/m",
        json_schema_extra={'doc_default': "the vehicle's (2e5)"})
    lateral_damping: NonNegative | None = Field(
        None, description="lateral damping between the car ends, N s/m",
        json_schema_extra={'doc_default': "the vehicle's (1e4)"})
    vertical_stiffness: NonNegative | None = Field(
        None, description="vertical stiffness between the car ends, N/m",
        json_schema_extra={'doc_default': "the vehicle's (2e5)"})
    vertical_damping: NonNegative | None = Field(
        None, description="vertical damping between the car ends, N s/m",
        json_schema_extra={'doc_default': "the vehicle's (1e4)"})
    height: float | None = Field(
        None, description="height of the couplers above the running surface, m",
        json_schema_extra={'doc_default': "the vehicle's (0.9)"})
    slack_mm: NonNegative | None = Field(
        None, description="free play of the draft gear along the train, mm (no force within +-slack/2)",
        json_schema_extra={'doc_default': "the vehicle's (0)"})


#: Most cars a train may have (the longest straddle-monorail trains run 8 cars).
MAX_TRAIN_CARS = 16


class TrainSection(Strict):
    """A train of identical cars of the case's vehicle, coupled end to end (:mod:`monorail_exu.model.train`)."""

    cars: Annotated[int, Field(ge=1, le=MAX_TRAIN_CARS)] = Field(
        description='number of cars of the case\'s vehicle, car 1 leading; every car is the full vehicle at its '
                    'own track position, car k behind car 1 by (k − 1) · `car_spacing_m`; at most 16',
        json_schema_extra={'doc_default': 'required'})
    car_spacing_m: Positive | None = Field(
        None, description='distance between the centres of two adjacent cars, m, more than the car body\'s '
                          '`length`',
        json_schema_extra={'doc_default': "`car_body.length` + `coupler.gap` of the vehicle (15.9 m)"})
    coupler: TrainCoupler = Field(
        default_factory=TrainCoupler,
        description="the couplers between adjacent car-body ends (a spring-damper per axis at the middle of the "
                    "gap, `docs/references.md` §16): `longitudinal_stiffness`, `longitudinal_damping`, "
                    "`lateral_stiffness`, `lateral_damping`, `vertical_stiffness`, `vertical_damping`, `height`, "
                    "`slack_mm`",
        json_schema_extra={'doc_default': "the vehicle's `coupler` section"})
    powered: Annotated[list[Annotated[int, Field(ge=1)]], Field(min_length=1)] | None = Field(
        None, description='the motored cars (1-based): in a run at varying speed (`run.speed_profile`) they share '
                          'the traction and the running resistance of the whole train, the others are pulled '
                          'through the couplers',
        json_schema_extra={'doc_default': 'every car'})


class CaseModel(Strict):
    format: Literal["monorail-case/1"] = Field(
        description='`monorail-case/1`')
    name: str | None = Field(
        None,
        description='case name (results folder)',
        json_schema_extra={'doc_default': 'file stem'})
    description: str = Field(
        "",
        description='free text')
    vehicle: str = Field(
        "chongqing-l2",
        description='a known vehicle name or a YAML path (relative to the case file)')
    overrides: dict[str, Any] = Field(
        default_factory=dict,
        description='dotted vehicle keys → new values, e.g. `air_spring.vertical_stiffness: '
                    '450000.0`')
    scale: dict[str, float] = Field(
        default_factory=dict,
        description='dotted vehicle keys → factors (lists scaled elementwise), e.g. '
                    '`car_body.mass: 1.5`')
    track: TrackSection = Field(default_factory=TrackSection)
    wheels: WheelsSection = Field(default_factory=WheelsSection)
    run: RunSection
    solver: SolverSection = Field(default_factory=SolverSection)
    output: OutputSection = Field(default_factory=OutputSection)
    train: TrainSection | None = Field(
        None,
        description="a train of `cars` cars of the vehicle with couplers between them (see **Trains**); the run "
                    "files' channels are then prefixed `car<k>_` and metrics.json gains `train` per run",
        json_schema_extra={'doc_default': 'none (one car)'})
