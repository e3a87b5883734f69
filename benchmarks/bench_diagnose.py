"""Wall time of a diagnosis, and where it goes.

Makes a synthetic field test (:func:`monorail_exu.diagnosis.synth.synthesize`: 4 runs of 60 s,
40/50/60/70 km/h, wheel out-of-round of 1 mm on both bogies; simulation time not
counted), then times ``diagnose`` on it (target: under 2 minutes on 2 cores) and prints
the time per step and a cProfile summary of the slowest functions.

    python benchmarks/bench_diagnose.py [--duration 60] [--effect wheel_oor] [--also beam_span] [--no-confirm]

``--also`` withholds a second effect in the same data set (two effects at once: the
diagnosis then also runs the forward selection of ``verdict.also``).
"""
from __future__ import annotations

import argparse
import cProfile
import io
import pstats
import tempfile
import time
from pathlib import Path

from monorail_exu.diagnosis import diagnose
from monorail_exu.diagnosis.synth import synthesize
from monorail_exu.files.measurement import read_measurement

PARAMETERS = {
    "none": {},
    "wheel_oor": {"eccentricity_mm": 1.0, "bogie": "both"},
    "wheel_polygon": {"order": 3, "amplitude_mm": 0.4},
    "beam_span": {"span_m": 25.0, "amplitude_mm": 3.0},
    "carbody_flexible_mode": {"frequency_hz": 7.0, "damping_ratio": 0.01},
    "parameter_mismatch": {"parameter": "air_spring.vertical_stiffness", "factor": 2.0},
    "local_defect": {"position_m": 250.0, "depth_mm": 10.0},
}


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--duration", type=float, default=60.0, help="record length per run, s")
    p.add_argument("--effect", default="wheel_oor", choices=sorted(PARAMETERS))
    p.add_argument("--also", choices=sorted(set(PARAMETERS) - {"none"}), help="a second effect in the data set")
    p.add_argument("--no-confirm", action="store_true", help="skip the time-domain confirmation")
    p.add_argument("--top", type=int, default=15, help="rows of the profile summary")
    args = p.parse_args()
    speeds = (40.0, 50.0, 60.0, 70.0)
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp) / "dataset"
        t0 = time.perf_counter()
        also = [(args.also, PARAMETERS[args.also])] if args.also else []
        synthesize(args.effect, PARAMETERS[args.effect], speeds, folder, duration_s=args.duration, seed=5, also=also)
        t_synth = time.perf_counter() - t0
        measurement = read_measurement(folder)
        profiler = cProfile.Profile()
        t0 = time.perf_counter()
        profiler.enable()
        d = diagnose(measurement, confirm=not args.no_confirm)
        profiler.disable()
        wall = time.perf_counter() - t0
    name = args.effect + (f" + {args.also}" if args.also else "")
    print(f"data set: {name}, {len(speeds)} runs of {args.duration:g} s at "
          f"{', '.join(f'{v:g}' for v in speeds)} km/h (synthesized in {t_synth:.1f} s, not counted)")
    print(f"diagnose: {wall:.1f} s wall (target < 120 s on 2 cores)"
          f"{'' if wall < 120 else '  -- OVER TARGET'}")
    print(f"verdict: {d.verdict.effect} {d.verdict.fit.parameters}; hold-out gap {d.before:.3f} -> "
          f"{d.after:.3f} dB (ratio {d.ratio:.3f}); also: {[(a.effect, a.fit.parameters) for a in d.also]}")
    print("time per step:")
    for k, v in d.timing_s.items():
        print(f"  {k:<32s} {v:7.2f} s")
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("cumulative").print_stats(args.top)
    print("profile (cumulative, top functions):")
    print("\n".join(line for line in out.getvalue().splitlines() if line.strip())[:6000])
    out = io.StringIO()
    pstats.Stats(profiler, stream=out).sort_stats("tottime").print_stats(args.top)
    print("profile (own time, top functions):")
    print("\n".join(line for line in out.getvalue().splitlines() if line.strip())[:6000])


if __name__ == "__main__":
    main()
