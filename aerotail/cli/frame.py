"""``aerotail frame``: the frame material budget and the frame-area optimiser."""

from __future__ import annotations

import math

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import design_errors, emit, json_option, progress, quantity_option
from geomtools.units import format_quantity
from drag_inducers.budget import max_frame_length_m
from drag_inducers.optimise import ExtentsModel, FrameLimits, optimise_frames

__all__ = ["frame_group"]

#: FrameLimits field -> the option that sets it.
LIMIT_OPTIONS = {
    "frame_length_m": "--frame-length",
    "max_width_m": "--max-width",
    "max_reach_m": "--max-reach",
    "min_rim_m": "--min-rim",
    "max_rim_m": "--max-rim",
    "min_rib_m": "--min-rib",
    "min_tip_gap_m": "--min-tip-gap",
    "min_ribs": "--min-ribs",
    "max_ribs": "--max-ribs",
    "extents": "--extents",
}

#: max_frame_length_m argument -> the option that sets it.
BUDGET_OPTIONS = {
    "balancer_mass_kg": "--balancer-mass",
    "fraction": "--fraction",
    "section_area_m2": "--section-diameter",
    "density_kg_per_m3": "--density",
}


@click.group("frame")
def frame_group() -> None:
    """Drag-inducer frames: material budget and area-optimal T frames."""


# ---------------------------------------------------------------------------
# budget


#: The SI unit of each budget value, as the JSON record holds it.
_SI_UNITS = {"balancer_mass_kg": "kg", "fraction": "", "section_diameter_m": "m", "section_area_m2": "m^2",
             "density_kg_per_m3": "kg/m^3", "frame_mass_budget_kg": "kg", "max_frame_length_m": "m"}

#: An optimisation's constraint names in the symbols of the table's caption.
_CONSTRAINT_WORDS = {"min_rim": "b >= min", "max_rim": "b <= max", "min_rib": "a >= min",
                     "min_tip_gap": "tip gap > min", "max_width": "w <= max", "max_reach": "reach <= max"}


def _render_budget(console: Console, record: dict) -> None:
    table = Table(title="Frame material budget")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("SI", justify="right")
    rows = (
        ("balancer mass m0", "balancer_mass_kg", "g"),
        ("mass fraction N", "fraction", "%"),
        ("section diameter d", "section_diameter_m", "mm"),
        ("section area a0", "section_area_m2", "mm2"),
        ("material density", "density_kg_per_m3", "g/cm3"),
        ("frame mass budget m0 N", "frame_mass_budget_kg", "g"),
        ("max frame length l", "max_frame_length_m", "cm"),
    )
    for label, key, unit in rows:
        value = record[key]
        table.add_row(label, format_quantity(value, unit), f"{value:.6g} {_SI_UNITS[key]}".strip())
    console.print(table)


@frame_group.command("budget")
@quantity_option("--balancer-mass", kind="mass", unit="g",
                 example="5g", positive=True, required=True,
                 help="Mass m0 of the whole balancer.")
@quantity_option("--fraction", kind="dimensionless", unit="1",
                 example="0.1", positive=True, required=True,
                 help="Share N of the balancer mass one frame may weigh, in (0, 1] (0.1 or 10%).")
@quantity_option("--section-diameter", kind="length", unit="mm",
                 example="2mm", positive=True, required=True,
                 help="Diameter d of the frame's round section.")
@quantity_option("--density", kind="density", unit="g/cm3",
                 example="1.11g/cm3", positive=True, required=True,
                 help="Density of the frame material.")
@json_option
def budget_command(balancer_mass: float, fraction: float, section_diameter: float,
                   density: float, json_out: bool) -> None:
    """Longest frame the mass budget allows: l = m0 N / (a0 rho), a0 = pi d^2 / 4."""
    section_area = math.pi * section_diameter**2 / 4.0
    with design_errors(BUDGET_OPTIONS):
        length = max_frame_length_m(
            balancer_mass_kg=balancer_mass,
            fraction=fraction,
            section_area_m2=section_area,
            density_kg_per_m3=density,
        )
    record = {
        "balancer_mass_kg": balancer_mass,
        "fraction": fraction,
        "section_diameter_m": section_diameter,
        "section_area_m2": section_area,
        "density_kg_per_m3": density,
        "frame_mass_budget_kg": balancer_mass * fraction,
        "max_frame_length_m": length,
    }
    emit(record, json_out, render=_render_budget)


# ---------------------------------------------------------------------------
# optimise


def _cm(value_m: float | None) -> str:
    return "" if value_m is None else f"{value_m * 100:.4g}"


def _render_optimisation(console: Console, record: dict) -> None:
    limits = record["limits"]
    best_n = record["best"]["n_ribs"] if record.get("best") else None
    bounds = [f"l = {format_quantity(limits['frame_length_m'], 'cm')}"]
    for key, words in (("max_width_m", "w <="), ("max_reach_m", "reach <="),
                       ("min_rim_m", "b >="), ("max_rim_m", "b <="),
                       ("min_rib_m", "a >="), ("min_tip_gap_m", "tip gap >")):
        value = limits.get(key)
        if value is not None and not (key in ("min_rib_m", "min_tip_gap_m") and value == 0):
            bounds.append(f"{words} {format_quantity(value, 'cm')}")
    table = Table(
        title="Area-optimal T frames",
        caption=", ".join(bounds) + f"; extents: {limits.get('extents', '')}; * = best",
    )
    for header in ("n", "b cm", "a cm", "A cm²", "w cm", "reach cm", "tip gap cm"):
        table.add_column(header, justify="right")
    table.add_column("active constraints / reason")
    for cand in record["candidates"]:
        mark = "*" if cand["n_ribs"] == best_n else " "
        n_cell = f"{mark}{cand['n_ribs']}"
        if not cand["feasible"]:
            table.add_row(n_cell, "", "", "", "", "", "", cand.get("reason") or "infeasible",
                          style="dim")
            continue
        table.add_row(
            n_cell,
            _cm(cand["rim_m"]),
            _cm(cand["rib_m"]),
            f"{cand['area_m2'] * 1e4:.4g}",
            _cm(cand["width_m"]),
            _cm(cand["reach_m"]),
            _cm(cand["tip_gap_m"]),
            ", ".join(_CONSTRAINT_WORDS.get(name, name) for name in cand["active_constraints"]) or "none",
            style="bold" if mark == "*" else None,
        )
    console.print(table)


@frame_group.command("optimise")
@quantity_option("--frame-length", kind="length", unit="cm",
                 example="12cm", positive=True, required=True,
                 help="Centre-line length l of the frame (all ribs and rims).")
@quantity_option("--max-width", kind="length", unit="cm",
                 example="5cm", positive=True, default=None,
                 help="Largest extent across rib 0's axis; no limit if omitted.")
@quantity_option("--max-reach", kind="length", unit="cm",
                 example="5cm", positive=True, default=None,
                 help="Largest extent along rib 0's axis; no limit if omitted.")
@quantity_option("--min-rim", kind="length", unit="mm", positive=True, default="2mm",
                 show_default=True, help="Shortest rim segment b.")
@quantity_option("--max-rim", kind="length", unit="mm",
                 example="20mm", positive=True, default=None,
                 help="Longest rim segment b; no limit if omitted.")
@quantity_option("--min-rib", kind="length", unit="mm",
                 example="5mm", nonnegative=True, default="0mm",
                 show_default=True, help="Shortest rib a (the rib is always > 0).")
@quantity_option("--min-tip-gap", kind="length", unit="mm",
                 example="1mm", nonnegative=True, default="0mm",
                 show_default=True, help="Neighbouring rim tips stay further apart than this.")
@click.option("--min-ribs", type=int, default=2, show_default=True,
              help="Fewest ribs to try (2 is the I frame).")
@click.option("--max-ribs", type=int, default=8, show_default=True, help="Most ribs to try.")
@click.option("--extents", type=click.Choice([model.value for model in ExtentsModel]),
              default=ExtentsModel.POLYGON.value,
              show_default=True,
              help="Width and reach model: the true polygon extents, or the published "
                   "closed forms.")
@json_option
def optimise_command(frame_length: float, max_width: float | None, max_reach: float | None,
                     min_rim: float, max_rim: float | None, min_rib: float, min_tip_gap: float,
                     min_ribs: int, max_ribs: int, extents: str, json_out: bool) -> None:
    """Largest-area T frame of a given length, for every rib count in range."""
    with design_errors(LIMIT_OPTIONS):
        limits = FrameLimits(
            frame_length_m=frame_length,
            max_width_m=max_width,
            max_reach_m=max_reach,
            min_rim_m=min_rim,
            max_rim_m=max_rim,
            min_rib_m=min_rib,
            min_tip_gap_m=min_tip_gap,
            min_ribs=min_ribs,
            max_ribs=max_ribs,
            extents=extents,
        )
        with progress(json_out) as bar:
            bar.add_task(f"optimising frames, n = {min_ribs}..{max_ribs}", total=None)
            result = optimise_frames(limits)
        result.best  # raises InfeasibleDesign, naming the conflicting limits
        record = result.to_record()
    emit(record, json_out, render=_render_optimisation)
