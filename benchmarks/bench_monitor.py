"""Throughput of the fleet monitor: recordings per minute per core, and its 1 -> 2 worker scaling.

Makes a synthetic fleet (:func:`monorail_exu.monitoring.synthesize_fleet`: ``--trains``
trains of one instrumented car, ``--recordings`` recordings each of ``--duration`` s at
varying speed; simulation time not counted), then runs the monitor on it in fresh output
folders (nothing cached): with 1 worker, with 2 workers (a process pool), and with
``--dask`` on a Dask LocalCluster of 2 single-threaded workers. The thresholds are given,
so that only the recordings are timed. Prints the wall times, recordings per minute (per
core for the serial run), the speed-up 1 -> 2 and the load average of the machine before
and after (the machine may be shared: a speed-up well below 2 with a load above the core
count says the cores were not free)::

    python benchmarks/bench_monitor.py [--trains 2] [--recordings 3] [--duration 40] [--dask]
"""
from __future__ import annotations

import argparse
import os
import tempfile
import time
from pathlib import Path

from monorail_exu.monitoring.run import monitor
from monorail_exu.monitoring.synth_fleet import synthesize_fleet


def timed(fleet: Path, out: Path, **kwargs) -> tuple[float, object]:
    start = time.perf_counter()
    result = monitor(str(fleet), out, watch_mm=0.8, alarm_mm=1.6, **kwargs)
    return time.perf_counter() - start, result


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--trains", type=int, default=2)
    p.add_argument("--recordings", type=int, default=3, help="recordings per train")
    p.add_argument("--duration", type=float, default=40.0, help="recorded length, s")
    p.add_argument("--dask", action="store_true", help="also on a Dask LocalCluster of 2 workers")
    args = p.parse_args()
    trains = [{"train": f"T{k + 1:02d}", "car": 1 + k % 4, "wear": {"front": (0.2 + 0.1 * k, 0.6)}}
              for k in range(args.trains)]
    with tempfile.TemporaryDirectory(prefix="bench_monitor_") as tmp:
        tmp = Path(tmp)
        synthesize_fleet(tmp / "fleet", trains, days=[14 * j for j in range(args.recordings)],
                         duration_s=args.duration, seed=3)
        n = args.trains * args.recordings
        load0 = os.getloadavg()
        t1, r1 = timed(tmp / "fleet", tmp / "out1", workers=1)
        t2, r2 = timed(tmp / "fleet", tmp / "out2", workers=2)
        same = r1.wheels == r2.wheels
        print(f"{n} recordings of {args.duration:g} s (orders 1-3, both bogies)")
        print(f"1 worker : {t1:7.1f} s, {60 * n / t1:6.2f} recordings per minute per core")
        print(f"2 workers: {t2:7.1f} s, {60 * n / t2:6.2f} recordings per minute; speed-up {t1 / t2:.2f}; "
              f"same results: {same}")
        if args.dask:
            from distributed import Client, LocalCluster

            with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None) as cl, \
                    Client(cl) as client:
                client.run(lambda: None)
                td, rd = timed(tmp / "fleet", tmp / "out3", scheduler=client)
            print(f"Dask LocalCluster (2 workers): {td:7.1f} s, {60 * n / td:6.2f} recordings per minute; "
                  f"speed-up {t1 / td:.2f}; same results: {rd.wheels == r1.wheels}")
        print(f"load average before {load0[0]:.2f}, after {os.getloadavg()[0]:.2f} ({os.cpu_count()} cores)")


if __name__ == "__main__":
    main()
