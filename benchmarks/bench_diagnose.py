"""Wall time of a diagnosis, and where it goes.

Makes a synthetic field test (:func:`monorail_exu.diagnosis.synth.synthesize`: 4 runs of 60 s,
40/50/60/70 km/h, wheel out-of-round of 1 mm on both bogies; simulation time not
counted), then times ``diagnose`` on it (target: under 2 minutes on 2 cores) and prints
the time per step and a cProfile summary of the slowest functions.

    python benchmarks/bench_diagnose.py [--duration 60] [--effect wheel_oor] [--also beam_span] [--no-confirm]

``--also`` withholds a second effect in the same data set (two effects at once: the
diagnosis then also runs the forward selection of ``verdict.also``).

``--varying-speed`` instead times ``diagnose`` on 4 runs at varying speed against the same
at constant speed (the same effect, seed and record length), alternating the two
``--repeat`` times in one process, and prints the ratio of the medians (target: within
3x; ``--json FILE`` writes the figures). ``--profile wander`` (default) holds 40/50/60/70
km/h roughly (+-5 %: ``wander:40,...``); ``--profile ramp`` accelerates and brakes
(``ramp:30-45, ramp:40-55, braking:65-50, braking:75-60``) against the runs' mean speeds.

    python benchmarks/bench_diagnose.py --varying-speed [--profile wander|ramp] [--repeat 3] [--json out.json]
"""
from __future__ import annotations

import argparse
import cProfile
import io
import json
import pstats
import statistics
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


#: The runs of ``--varying-speed`` (synth's --speeds items) and their constant-speed twins.
PROFILES = {
    "wander": (["wander:40", "wander:50", "wander:60", "wander:70"], [40.0, 50.0, 60.0, 70.0]),
    "ramp": (["ramp:30-45", "ramp:40-55", "braking:65-50", "braking:75-60"], [37.5, 47.5, 57.5, 67.5]),
}


def varying_against_constant(args) -> None:
    """``diagnose`` at varying speed against constant speed, alternating, one process."""
    varying, constant = PROFILES[args.profile]
    times = {"varying": [], "constant": []}
    verdicts = {}
    with tempfile.TemporaryDirectory() as tmp:
        sets = {}
        for kind, speeds in (("varying", varying), ("constant", constant)):
            folder = Path(tmp) / kind
            synthesize(args.effect, PARAMETERS[args.effect], speeds, folder, duration_s=args.duration, seed=5)
            sets[kind] = read_measurement(folder)
        for _ in range(args.repeat):
            for kind in ("constant", "varying"):
                t0 = time.perf_counter()
                d = diagnose(sets[kind], confirm=not args.no_confirm)
                times[kind].append(time.perf_counter() - t0)
                verdicts[kind] = (d.verdict.effect, d.verdict.fit.parameters, round(d.ratio, 4), dict(d.timing_s))
    med = {k: statistics.median(v) for k, v in times.items()}
    ratio = med["varying"] / med["constant"]
    print(f"diagnose, {len(varying)} runs of {args.duration:g} s, effect {args.effect}, "
          f"{args.repeat} alternating repeats")
    for kind, speeds in (("constant", constant), ("varying", varying)):
        print(f"  {kind:<9s} {', '.join(str(v) for v in speeds)}: median {med[kind]:.1f} s "
              f"(runs {', '.join(f'{x:.1f}' for x in times[kind])}); verdict {verdicts[kind][0]} "
              f"{verdicts[kind][1]}, hold-out ratio {verdicts[kind][2]}")
    print(f"ratio varying / constant: {ratio:.2f} (target <= 3){'' if ratio <= 3 else '  -- OVER TARGET'}")
    for kind in ("constant", "varying"):
        print(f"time per step, {kind}:")
        for k, v in verdicts[kind][3].items():
            print(f"  {k:<32s} {v:7.2f} s")
    if args.json:
        Path(args.json).write_text(json.dumps({
            "profile": args.profile, "effect": args.effect, "duration_s": args.duration, "repeat": args.repeat,
            "varying_runs": varying, "constant_kmh": constant, "seconds": times, "median_s": med,
            "ratio": ratio, "verdicts": {k: {"effect": v[0], "parameters": v[1], "holdout_ratio": v[2],
                                              "timing_s": v[3]} for k, v in verdicts.items()}},
            indent=2, default=float) + "\n")


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--duration", type=float, default=60.0, help="record length per run, s")
    p.add_argument("--effect", default="wheel_oor", choices=sorted(PARAMETERS))
    p.add_argument("--also", choices=sorted(set(PARAMETERS) - {"none"}), help="a second effect in the data set")
    p.add_argument("--no-confirm", action="store_true", help="skip the time-domain confirmation")
    p.add_argument("--top", type=int, default=15, help="rows of the profile summary")
    p.add_argument("--varying-speed", action="store_true",
                   help="time 4 runs at varying speed against 4 at constant speed (ratio)")
    p.add_argument("--profile", default="wander", choices=sorted(PROFILES), help="runs of --varying-speed")
    p.add_argument("--repeat", type=int, default=3, help="alternating repeats of --varying-speed")
    p.add_argument("--json", help="write the --varying-speed figures to this file")
    args = p.parse_args()
    if args.varying_speed:
        varying_against_constant(args)
        return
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
