"""
# A flexible guideway: the car on 22 m spans

`cases/chongqing_guideway.yaml`: the main case (6 mm eccentricity on every driving tyre, class-6
track) on simply supported 22 m spans of the Chongqing PC beam, first vertical bending mode
5.24 Hz. At 55 km/h the out-of-round line v / C (5.1 Hz) meets that mode: the spans ring
(dynamic amplification about 2.1) and give way under the tyres at the line's frequency, so the
car body's vertical Sperling index falls against the rigid beam's (3.44 against 4.15). Cut down
to one speed and a 10 s record after a 4 s run-in.
"""
import matplotlib.pyplot as plt

import monorail_exu as mx
from monorail_exu.simulation.guideway_plots import plot_guideway

changes = {"run.speeds_kmh": [55], "run.duration_s": 10, "run.run_in_s": 4}
flexible = mx.load_case("../../cases/chongqing_guideway.yaml", changes)
rigid = flexible.with_overrides({"track.guideway": None})
runs = {"flexible": mx.simulate_run(flexible, 55.0), "rigid": mx.simulate_run(rigid, 55.0)}
for key, value in runs["flexible"].guideway_metrics.items():
    print(f"{key}: {value}")
for name, run in runs.items():
    acc = run.response["carbody_front_z"]
    print(f"{name} beam: car-body front vertical Sperling {mx.sperling_index(acc, 200.0):.2f}")

# %%
# Every crossed span at mid-span: the deflection against the L/800 limit and the deck's
# accelerations (the run's own figure, `plots/run_55kmh_guideway.png` of `monorail-exu run`).
fig = plot_guideway(runs["flexible"].guideway, 22.0, title="55 km/h")

# %%
# The car body's front vertical acceleration spectrum on both beams: the line at v / C.
fig, ax = plt.subplots(figsize=(7, 3.5), layout="constrained")
for name, run in runs.items():
    frequency_hz, amplitude = mx.amplitude_spectrum(run.response["carbody_front_z"], 200.0, window="hann")
    ax.plot(frequency_hz, amplitude, label=f"{name} beam", lw=0.8)
ax.set_xlim(0, 20)
ax.set_xlabel("frequency [Hz]")
ax.set_ylabel("amplitude [m/s²]")
ax.legend()
plt.show()
