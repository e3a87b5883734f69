"""The figures a run writes into ``plots/`` (``output.plots``): which, and under what names."""
from __future__ import annotations

from pathlib import Path

from monorail_exu.files.atomic import save_figure

#: Resolution of the written PNGs, dots per inch.
DPI = 110


def has_out_of_round(case) -> bool:
    """True where some wheel is out of round (a harmonic of non-zero amplitude)."""
    return any(d.amplitude_mm > 0 for d in case.wheels.out_of_round)


def run_figures(result) -> dict[str, object]:
    """File name -> matplotlib Figure of every plot of a case's results.

    Per run ``run_<v>kmh_spectra.png`` (vertical) and ``run_<v>kmh_spectra_lateral.png``, with the
    out-of-round lines only where a wheel is out of round; ``run_<v>kmh_accelerations.png``
    (time histories of the car-body and bogie accelerations); ``run_<v>kmh_tyre_forces.png``
    (driving, guide and stabilizing tyre forces, where the forces were recorded); on a curved
    route ``run_<v>kmh_along_route.png`` (car-body roll and tyre forces against route position,
    the transitions and curves shaded); on a flexible guideway ``run_<v>kmh_guideway.png``
    (every crossed span's mid-span deflection with the L/800 limit and its deck accelerations);
    and per case ``comfort_against_speed.png`` (Sperling W and N_MV with the grade bands). A train's
    are those of its worst cars (:func:`_train_figures`).
    """
    from monorail_exu.simulation.comfort_plots import plot_comfort_against_speed
    from monorail_exu.simulation.guideway_plots import plot_guideway
    from monorail_exu.simulation.route_plots import plot_along_route

    if result.case.train is not None:
        return _train_figures(result)
    lines = has_out_of_round(result.case)
    figures: dict[str, object] = {}
    for r in result.runs:
        stem = r.name.removesuffix(".csv")
        figures.update(_car_figures(stem, r.response, r.forces, r.rolling_circumference_m, lines, r.name))
        if r.along_route is not None and result.case.route is not None:
            figures[f"{stem}_along_route.png"] = plot_along_route(
                result.case.route, r.along_route, r.forces, title=f"{r.response.speed_kmh:g} km/h ({r.name})")
        if r.guideway is not None:
            figures[f"{stem}_guideway.png"] = plot_guideway(
                r.guideway, min(result.case.track.guideway.span_list),
                title=f"{r.response.speed_kmh:g} km/h ({r.name})")
    figures["comfort_against_speed.png"] = plot_comfort_against_speed(result.metrics)
    return figures


def _car_figures(stem: str, response, forces: dict, circumference: float, lines: bool, label: str) -> dict:
    """One car's figures of one run: spectra (vertical, lateral), accelerations, tyre forces."""
    from monorail_exu.simulation.force_plots import plot_tyre_forces
    from monorail_exu.simulation.history_plots import plot_accelerations
    from monorail_exu.simulation.run_plots import plot_run_spectra

    figures = {}
    for axis, suffix in (("z", ""), ("y", "_lateral")):
        figures[f"{stem}_spectra{suffix}.png"] = plot_run_spectra(
            response, rolling_circumference_m=circumference, axis=axis, mark_lines=lines)
    figures[f"{stem}_accelerations.png"] = plot_accelerations(response)
    tyres = plot_tyre_forces(forces, title=f"tyre forces, {response.speed_kmh:g} km/h ({label})")
    if tyres is not None:
        figures[f"{stem}_tyre_forces.png"] = tyres
    return figures


def _train_figures(result) -> dict[str, object]:
    """A train's figures: :func:`run_figures`' per-run and per-case figures of every run's worst car
    (:func:`~monorail_exu.simulation.train_results.figure_cars`: the one the eye goes to), named
    ``..._car<k>...``; the other cars' numbers are all in ``metrics.json``."""
    from monorail_exu.simulation.comfort_plots import plot_comfort_against_speed
    from monorail_exu.simulation.train_results import car_case_metrics, car_channels, car_response, figure_cars

    lines = has_out_of_round(result.case)
    figures: dict[str, object] = {}
    for k in figure_cars(result.metrics):
        for r in result.runs:
            stem = f"{r.name.removesuffix('.csv')}_car{k}"
            forces = {"time": r.forces["time"], **car_channels(r.forces, k)}
            figures.update(_car_figures(stem, car_response(r.response, k), forces, r.rolling_circumference_m,
                                        lines, f"{r.name}, car {k}"))
        figures[f"comfort_against_speed_car{k}.png"] = plot_comfort_against_speed(car_case_metrics(result.metrics, k))
    return figures


def write_run_figures(result, folder: Path) -> list[Path]:
    """Write :func:`run_figures` into ``folder`` (created); return the paths written."""
    folder.mkdir(exist_ok=True)
    written = []
    for name, fig in run_figures(result).items():
        save_figure(fig, folder / name, dpi=DPI)
        written.append(folder / name)
    return written
