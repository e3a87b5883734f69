"""The leading sections of ``results/paper/README.md``: the study's conclusions under every
reading of the runout (from ``conclusions.csv``), why, from the modes, which reading
reproduces which statement, the modelling-choice sensitivity and the picket-fence bias."""
from __future__ import annotations

import math

from monorail_exu.config.case import Case
from monorail_exu.paper.readings import READINGS, VARIANT_READINGS, model_variants
from monorail_exu.paper.settings import SPEEDS_KMH, Reproduction
from monorail_exu.paper.verdicts import AGREES, CONCLUSIONS, CONSISTENT

MODE_LABELS = ("carbody_bounce", "carbody_pitch", "bogie_front_bounce", "bogie_front_pitch")


def reading_facts(rep: Reproduction, case: Case) -> dict:
    """Numbers the reading sections quote: the modes (undamped and damped), the axle phase of
    the track-fixed reading, the air spring's omega c_s / k_s at the line, the lines per reading."""
    from monorail_exu.linear.modes import case_modes

    modes = {m.label: m for m in case_modes(case, 60.0)}
    out = {"modes": {}}
    for label in MODE_LABELS:
        m = modes[label]
        out["modes"][label] = {"undamped_hz": round(m.frequency_hz, 3), "damping_ratio": round(m.damping_ratio, 3),
                               "damped_hz": round(m.frequency_hz * math.sqrt(max(0.0, 1 - m.damping_ratio ** 2)), 3)}
    c = rep.facts["rolling_circumference_m"]
    b = case.vehicle.driving_tyre.wheelbase
    out["axle_phase_deg"] = round(math.degrees(2 * math.pi * b / c) % 360, 1)
    out["axle_bounce_share"] = round(abs(math.cos(math.pi * b / c)), 3)
    s = case.vehicle.air_spring
    out["damping_over_stiffness"] = {v: round(2 * math.pi * rep.facts["oor_frequency_hz"][v]
                                              * s.vertical_damping / s.vertical_stiffness, 2) for v in SPEEDS_KMH}
    out["line"] = {rd.name: {r["speed_kmh"]: round(r["carbody_front_z_amplitude_mean"], 3)
                             for r in rep.tables["fig12_readings"] if r["reading"] == rd.name} for rd in READINGS}
    out["rise_peak"] = {rd.name: max((r for r in rep.tables["fig12_readings"] if r["reading"] == rd.name),
                                     key=lambda r: r["sperling_rise_mean"])["speed_kmh"] for rd in READINGS}
    out["verdicts"] = {f'{conclusion_key(r["conclusion"])} {r["reading"]}': r["verdict"]
                       for r in rep.tables["conclusions"]}
    return out


def conclusion_key(text: str) -> str:
    """``1b`` of ``(1b) the rise of W ...``."""
    return text[1:text.index(")")]


def verdict_sentence(rows: list[dict], key: str) -> str:
    """One conclusion's verdicts under every reading and the variants that change one, from
    the rows of ``conclusions.csv``: ``(1b) ...: agrees under `track_fixed`, ...``."""
    text = CONCLUSIONS[key]
    sel = [r for r in rows if r["conclusion"] == text]
    return f"{text}: " + ", ".join(f"{r['verdict']} under `{r['reading']}`" for r in sel)


def _pivot(rows: list[dict]) -> list[str]:
    names = [rd.name for rd in READINGS]
    lines = ["| conclusion of the study | " + " | ".join(f"`{n}`" for n in names) + " | modelling variants that "
             "change the verdict |", "|---" * (len(names) + 2) + "|"]
    for text in CONCLUSIONS.values():
        sel = {r["reading"]: r["verdict"] for r in rows if r["conclusion"] == text}
        changed = [f"`{k}`: {v}" for k, v in sel.items() if k not in names]
        lines.append(f"| {text} | " + " | ".join(f"**{sel[n]}**" if sel[n] in (AGREES, CONSISTENT) else sel[n]
                                                 for n in names)
                     + f" | {'; '.join(changed) or '—'} |")
    return lines


def _who_reproduces(rows: list[dict]) -> list[str]:
    out = []
    for text in CONCLUSIONS.values():
        agree = [r["reading"] for r in rows if r["conclusion"] == text and r["verdict"] in (AGREES, CONSISTENT)]
        who = ", ".join(f"`{a}`" for a in agree) if agree else "no reading or variant"
        out.append(f"- {text}: {who} reproduce{'s' if len(agree) <= 1 else ''} it.")
    return out


def _modes_text(f: dict, rep: Reproduction) -> list[str]:
    m = f["modes"]
    oor = rep.facts["oor_frequency_hz"]
    line = f["line"]

    def mode(label):
        return (f"{m[label]['undamped_hz']:.2f} Hz undamped ({m[label]['damped_hz']:.2f} Hz damped, "
                f"damping ratio {m[label]['damping_ratio']:.2f})")

    def peak(name):
        return max(line[name], key=lambda v: line[name][v])

    def verdict(k, name):
        return f["verdicts"][f"{k} {name}"]

    def amps(name):
        return "line in m/s²: " + ", ".join(f"{a:.2f} at {v:g}" for v, a in line[name].items()) + " km/h"

    lines = [
        "Mode frequencies below are given both ways: *undamped* |λ|/2π of the damped model's eigenvalue",
        "and *damped* Im(λ)/2π = f √(1 − ζ²). Car-body bounce " + mode("carbody_bounce") + ", pitch "
        + mode("carbody_pitch") + "; front bogie bounce " + mode("bogie_front_bounce") + ", pitch "
        + mode("bogie_front_pitch") + ". The line v/C is at "
        + ", ".join(f"{x:.2f} Hz at {v:g} km/h" for v, x in oor.items()) + ".",
        "",
        f"- `in_phase`: the four driving tyres of a bogie push together, so the line drives the bogie's bounce; "
        f"the car-body line is largest at "
        f"{peak('in_phase'):g} km/h ({amps('in_phase')}), the W rise at {f['rise_peak']['in_phase']:g} km/h "
        f"(1b: {verdict('1b', 'in_phase')}). "
        "The bogie mass moves the bogie's bounce across the speeds' v/C "
        f"(4: {verdict('4', 'in_phase')}). The car body is far above its own bounce mode and feels the air-spring "
        "force (k_s + iω c_s) times the bogie's motion, over its mass "
        f"(3: {verdict('3', 'in_phase')}; 2, with the rolling circumference held: {verdict('2', 'in_phase')}). "
        "At the line ω c_s / k_s is " + ", ".join(f"{x:.2f} at {v:g}" for v, x in f["damping_over_stiffness"].items())
        + " km/h: the damping force is "
        + f"{min(f['damping_over_stiffness'].values()):.2f}–{max(f['damping_over_stiffness'].values()):.2f} "
        f"times the spring force (6: {verdict('6', 'in_phase')}).",
        f"- `track_fixed`: each tyre sees one irregularity fixed to the beam at its own track position; the two "
        f"axles of a bogie are {f['axle_phase_deg']:.1f}° apart (wheelbase over C), so the bogie pitches instead "
        f"of bouncing (the bounce share |cos(π b / C)| is {f['axle_bounce_share']:.3f}). Pitch about the bogie "
        "centre passes hardly any vertical force into the air springs; what reaches the car body is largest at "
        f"{peak('track_fixed'):g} km/h ({amps('track_fixed')}), the W rise at "
        f"{f['rise_peak']['track_fixed']:g} km/h (1b: {verdict('1b', 'track_fixed')}); "
        f"the air-spring stiffness and damping act on a much smaller bounce (3: {verdict('3', 'track_fixed')}, "
        f"6: {verdict('6', 'track_fixed')}). A heavier car body also shortens the rolling circumference and with "
        "it the axle phase, which brings back some bounce: verdict (2) reads the sweep with the circumference "
        f"held ({verdict('2', 'track_fixed')}); the evidence column gives the circumference's own effect.",
        f"- `random`: each tyre's phase drawn at random; the bogie's bounce input is the mean of four unit phasors, "
        f"on average between the two cases above ({amps('random')}, mean over the seeds), with a wide spread "
        "over the seeds (`fig12_readings.csv`); its largest mean line is at "
        f"{peak('random'):g} km/h (1b: {verdict('1b', 'random')}).",
    ]
    return lines


def _rules_text(rep: Reproduction) -> list[str]:
    """How the verdicts are decided: seeds and standard errors, the split of (1), the check (5),
    the circumference held in (2), the reservoir car made the same car (with its numbers)."""
    from monorail_exu.paper.readings import reading
    from monorail_exu.paper.settings import base_case
    from monorail_exu.paper.sweep_keys import line_frequency_hz, orifice_line_damping, same_car_damper

    vehicle = base_case(rep.settings).vehicle
    c = vehicle.air_spring.vertical_damping
    orifice = ", ".join(f"{orifice_line_damping(vehicle, line_frequency_hz(vehicle, v)) / 1e3:.1f} kN s/m at {v:g}"
                        for v in SPEEDS_KMH)
    damper = ", ".join(f"{same_car_damper(vehicle, v) / 1e3:.1f}" for v in SPEEDS_KMH)
    n = len(reading("random").seeds)
    return [
        f"How a verdict is decided. The `random` reading is run with {n} seeds; each difference a rule judges",
        "is taken seed by seed and given with its standard error (mean ± SE in the evidence column). A",
        "difference within two standard errors of its threshold is not decided: a rule with such a difference",
        "at some speed and no contrary one elsewhere says `undecided`; `partly` means true at some speeds and",
        "decidedly false at others. The deterministic readings have one seed and no standard error. The",
        "study's (1) holds two claims, judged apart: (1a) W rises, (1b) the rise is largest at the lowest",
        "speed. (5) is a self-consistency check, not a finding: the model imposes the runout once per",
        "revolution of a tyre on its loaded radius, so the line's wavelength is the rolling circumference",
        "by construction; `consistent` says the analysis finds it. The trends of (2), (3), (4) and (6) are",
        "read from the whole 20–200 % sweep (a line that falls at ×2 but rises somewhere in between is",
        "`mixed`, not `falls`). (2) reads the car-body mass with the rolling circumference held (the tyres'",
        "unloaded radius raised by the added static deflection, so that C, v/C and the axle phase stay",
        "nominal): a heavier car body otherwise also shortens C, which moves the line and, under",
        "`track_fixed`, the phase between a bogie's axles; the evidence gives the circumference alone (the",
        "nominal car on the heavier car's C) and both together at ×2. The `reservoir` variant is the same",
        f"car as the reference: its orifice adds {orifice} at the line v/C, so its parallel damper is the",
        f"reference's {c / 1e3:.1f} kN s/m less that ({damper} kN s/m) and the total damping at the line is the",
        "reference car's; its (3) scales k_s with the orifice's damping held (the damper gives back what the doubled",
        "orifice adds), its (6) the total damping at the line with the stiffness held (a point whose damper",
        "would be negative cannot be built and is left out).",
    ]


#: The modelling variant of a flexible guideway (:data:`~monorail_exu.paper.readings.MODEL_VARIANTS`).
GUIDEWAY_VARIANT = "guideway_22m"


def _guideway_text(rep: Reproduction) -> list[str]:
    """The paragraph on the bending beam: per deterministic reading the worst speed and W on
    the rigid and on the bending beam, and the verdicts of (3) and (4) on both (nothing where
    the variant did not run: the linear path of ``--quick`` holds no bending span)."""
    rows = [r for r in rep.tables["sensitivity"] if r["variant"] == GUIDEWAY_VARIANT]
    if not rows:
        return []
    from monorail_exu.config.guideway import GuidewaySection
    from monorail_exu.paper.readings import GUIDEWAY_22M

    f1 = GuidewaySection(**GUIDEWAY_22M).lowest_frequency_hz(vertical_only=True)
    band = ", ".join(f"{f:.2f}" for f in rep.facts["oor_frequency_hz"].values())
    verdicts = rep.facts.get("variant_verdicts", {})
    base = {(r["conclusion"], r["reading"]): r["verdict"] for r in rep.tables["conclusions"]}
    lines = ["", f"### A bending beam (`{GUIDEWAY_VARIANT}`)", "",
             f"The same car on simply supported {GUIDEWAY_22M['span_m']:g} m spans of the Chongqing PC section",
             f"(`track.guideway`; first vertical bending mode {f1:.2f} Hz, beside the out-of-round line at {band} Hz",
             "at 40-70 km/h) against the rigid beam, under each deterministic reading:", ""]
    for name in VARIANT_READINGS:
        mine = sorted((r for r in rows if r["reading"] == name), key=lambda r: r["speed_kmh"])
        if not mine:
            continue
        worst_rigid = max(mine, key=lambda r: r["reference_sperling"])["speed_kmh"]
        worst_beam = max(mine, key=lambda r: r["sperling_with_oor"])["speed_kmh"]
        w = ", ".join(f"{r['reference_sperling']:.2f} → {r['sperling_with_oor']:.2f} at {r['speed_kmh']:g}"
                      for r in mine)
        line = ", ".join(f"{r['amplitude_change_pct']:+.0f} % at {r['speed_kmh']:g}" for r in mine)
        label = f"{name}+{GUIDEWAY_VARIANT}"
        said = []
        for key in ("3", "4", "2", "6"):
            text = CONCLUSIONS[key]
            rigid, beam = base.get((text, name)), verdicts.get(label, {}).get(key)
            if rigid and beam:
                said.append(f"{text}: {rigid} on the rigid beam, {beam} on the bending one")
        worst = (f"the worst speed stays {worst_rigid:g} km/h" if worst_rigid == worst_beam else
                 f"the worst speed moves from {worst_rigid:g} to {worst_beam:g} km/h")
        lines.append(f"- `{name}`: vertical W (front floor, rigid → bending beam) {w} km/h; {worst}; the "
                     f"car-body line changes by {line} km/h. " + "; ".join(said) + ".")
    return lines


def readings_sections(rep: Reproduction) -> list[str]:
    """Markdown lines of the leading sections."""
    rows = rep.tables["conclusions"]
    f = rep.facts["readings"]
    variants = ", ".join(f"`{v.name}` ({v.description})" for v in model_variants(rep.settings.sweep_mode))
    lines = [
        "## The study's conclusions under every reading (`conclusions.csv`)",
        "",
        "The study does not say how the runout is phased over the eight driving tyres. Each verdict below is",
        "computed from this run by a rule in `monorail_exu/paper/verdicts.py` (its docstring says exactly what",
        "is compared); the evidence column of `conclusions.csv` gives the numbers. Readings:",
        "",
    ]
    lines += [f"- `{rd.name}`: {rd.description}." for rd in READINGS]
    lines += [
        f"- modelling variants, under {', '.join(f'`{r}`' for r in VARIANT_READINGS)}: {variants}; a",
        "  `<reading>+<variant>` row appears only where the variant changes that reading's verdict.",
        "",
        *_rules_text(rep),
        "",
    ]
    lines += _pivot(rows)
    lines += ["", "| conclusion | reading | verdict | evidence |", "|---|---|---|---|"]
    lines += [f"| {r['conclusion']} | `{r['reading']}` | {r['verdict']} | {r['evidence']} |" for r in rows]
    lines += ["", "Which reading reproduces which statement of the study:", ""] + _who_reproduces(rows)
    lines += ["", "### Why, from the modes", ""] + _modes_text(f, rep)
    lines += ["", "### Modelling choices (`sensitivity.csv`)", "",
              "Car-body floor line amplitude at v/C and vertical W (front floor) with one modelling choice changed, "
              "beside the reference model of the same reading:", "",
              "| reading | variant | speed | line [m/s²] | reference | change | W | reference W |",
              "|---|---|---|---|---|---|---|---|"]
    lines += [f"| `{r['reading']}` | {r['variant']} | {r['speed_kmh']:g} km/h | {r['carbody_front_z_amplitude']:.3f} | "
              f"{r['reference_amplitude']:.3f} | {r['amplitude_change_pct']:+.0f} % | {r['sperling_with_oor']:.2f} | "
              f"{r['reference_sperling']:.2f} |" for r in rep.tables["sensitivity"]]
    lines += _guideway_text(rep)
    seg = rep.tables["sperling_segments"]
    long_s = seg[0]["long_segment_s"]
    bias = {r["speed_kmh"]: r["line_bias_5s_pct"] for r in seg}
    best = max(bias, key=lambda v: bias[v])
    others = [b for v, b in bias.items() if v != best]
    lines += ["", "### The picket-fence bias of GB 5599 (`sperling_segments.csv`)", "",
              "GB 5599's spectral W sums the DFT lines of each rectangular segment. A line that falls between two",
              "of them spreads over several and loses W (up to about 6 % at half a bin for a pure line; the",
              "bias column is computed with the index itself on a pure sinusoid at v/C). The 5 s bins (0.2 Hz)",
              f"hold the {best:g} km/h line best ({bias[best]:+.1f} %) and cut the others by "
              f"{-max(others):.1f}–{-min(others):.1f} %, which favours {best:g} km/h in Table 2",
              f"and Fig. 12. W from {long_s:g} s segments beside it:", "",
              f"| speed | source | W, 5 s | bias at v/C, 5 s | W, {long_s:g} s | bias at v/C, {long_s:g} s |",
              "|---|---|---|---|---|---|"]
    lines += [f"| {r['speed_kmh']:g} km/h | {r['source']} | {r['sperling_5s']:.2f} | {r['line_bias_5s_pct']:+.1f} % | "
              f"{r['sperling_long']:.2f} | {r['line_bias_long_pct']:+.1f} % |" for r in seg]
    return lines + [""]
