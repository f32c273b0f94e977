"""``aerotail gears strength``: root bending stress of a built pair's teeth along the turn.

The rating itself is :func:`gears.strength.pair_strength`.  It needs the
teeth as cut, located on their pitch curves (each tooth's centre, its
flanks, the rack that cut it), which the profiles written as CSV no longer
carry; so the pair is rebuilt from the design record in ``mesh_check.json``
with :func:`gears.pair.build_pair`, which is deterministic: the same design
cuts the same teeth.  The record is read as input by
:func:`gears.pair_record.read_pair_record`: checked as ``gears build``
checks its options (its sampling and cutting resolution within
:data:`gears.limits.PAIR_RESOLUTION_RANGES`) and held to
``pitch_curves.csv``.  The rebuilt pair must agree with the record (module, teeth on each gear,
verdict), or the folder is refused.  A pair that does not mesh is refused
too: its teeth do not carry the load the way the rating assumes (and its
folder holds no STLs to print).

:mod:`aerotail.cli.gears` adds the command to its group; the helpers it
shares with the other gear commands are in :mod:`aerotail.cli.gears_common`.
"""

from __future__ import annotations

import math
from pathlib import Path

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import (
    design_errors,
    emit,
    fail,
    json_option,
    os_reason,
    progress,
    quantity_option,
)
from aerotail.cli.gears_common import REQUIREMENT_FIELDS, help_mass, help_span, plot_target
from gears import limits
from gears.pair import build_pair
from gears.pair_record import MeshingRecord
from gears.pair_record import read_pair_record
from gears.requirements import JumpRequirements
from gears.strength import PrintLayers, pair_strength, spring_torque, strength_plot
from geomtools.materials import MATERIALS, get_material
from geomtools.records import RecordFileError

__all__ = ["strength_command"]

#: Fields of the inputs -> the options that set them.
STRENGTH_FIELDS = {
    "torque_N_m": "--torque",
    "material": "--material",
    "layers": "--layers",
    **REQUIREMENT_FIELDS,
}


def _check_rebuilt(folder: Path, built, check: MeshingRecord) -> None:
    """Refuse a folder whose record the rebuilt pair does not reproduce."""
    found = {"module": built.cutter.module_m, "driving teeth": len(built.driving_teeth),
             "driven teeth": len(built.driven_teeth), "meshes": built.mesh.meshes}
    recorded = {"module": check.module_m, "driving teeth": check.driving_teeth,
                "driven teeth": check.driven_teeth, "meshes": check.meshes}
    off = [name for name in found
           if (not math.isclose(found[name], recorded[name], rel_tol=1e-9) if name == "module"
               else found[name] != recorded[name])]
    if off:
        fail(None, None, f"{folder}: the pair rebuilt from its mesh_check.json differs from the "
                         f"record in {', '.join(off)} (recorded {', '.join(str(recorded[n]) for n in off)}, "
                         f"rebuilt {', '.join(str(found[n]) for n in off)}); build it anew")


#: Teeth the human table lists: the weakest first.
_SHOWN_TEETH = 5


def _render(console: Console, record: dict) -> None:
    weakest = record["weakest_tooth"]
    torque = record["torque"]
    source = (f"spring, {torque['full_torque_N_m']:.4g} N m at full charge" if torque["kind"] == "spring"
              else f"constant {torque['torque_N_m']:.4g} N m")
    summary = Table(title=f"tooth strength: {record['material']} printed {record['layers']}")
    summary.add_column("quantity")
    summary.add_column("value", justify="right")
    for name, value in (
            ("minimum safety factor", f"{record['min_safety_factor']:.3g}"),
            ("weakest tooth", f"{weakest['gear']} {weakest['index']}"),
            ("at driving angle", f"{math.degrees(record['weakest_theta_rad']):.1f} deg"),
            ("its root stress", f"{record['max_stress_Pa'] / 1e6:.3g} MPa"),
            ("allowable stress", f"{record['allowable_stress_Pa'] / 1e6:.3g} MPa"),
            ("driving torque", source)):
        summary.add_row(name, value)
    console.print(summary)
    loaded = [t for t in record["driving_teeth"] + record["driven_teeth"] if t["loaded"]]
    loaded.sort(key=lambda t: t["safety_factor"])
    table = Table(title=f"the {min(_SHOWN_TEETH, len(loaded))} weakest of {len(loaded)} teeth")
    for column in ("gear", "tooth", "Y", "K_f", "max stress", "at theta", "safety"):
        table.add_column(column, justify="left" if column == "gear" else "right")
    for tooth in loaded[:_SHOWN_TEETH]:
        table.add_row(tooth["gear"], str(tooth["index"]), f"{tooth['form_factor']:.3f}",
                      f"{tooth['stress_factor']:.3f}", f"{tooth['max_stress_Pa'] / 1e6:.3g} MPa",
                      f"{math.degrees(tooth['theta_at_max_rad']):.1f} deg",
                      f"{tooth['safety_factor']:.3g}")
    console.print(table)
    if "plot" in record:
        console.print(f"plot: {record['plot']}")


def _optional_requirement(*decls, **kwargs):
    return quantity_option(*decls, positive=True, default=None, **kwargs)


@click.command("strength")
@click.argument("pair_dir")
@quantity_option("--torque", "torque_N_m", kind="torque", unit="N*m", positive=True, default=None,
                 example="0.3N*m",
                 help="Constant driving torque (exactly one of --torque and --spring-from-design).")
@click.option("--spring-from-design", "spring", is_flag=True, default=False,
              help="Drive with the jump's torsion spring, unwinding linearly over the design's "
                   "turn (needs --body-mass, --jump-height, --stroke).")
@_optional_requirement("--body-mass", "body_mass_kg", kind="mass", unit="g", example="100g",
                       help=f"With --spring-from-design: body mass M, "
                            f"{help_span(limits.BODY_MASS_RANGE_KG, help_mass)}.")
@_optional_requirement("--jump-height", "jump_height_m", kind="length", unit="m", example="1m",
                       help=f"With --spring-from-design: apex height h, "
                            f"{help_span(limits.JUMP_HEIGHT_RANGE_M)}.")
@_optional_requirement("--stroke", "stroke_m", kind="length", unit="m", example="0.2m",
                       help=f"With --spring-from-design: stroke x_max, {help_span(limits.STROKE_RANGE_M)}.")
@click.option("--material", default="pla", show_default=True,
              help=f"Print material, one of {', '.join(MATERIALS)} (only those with a bending "
                   f"strength on record can be rated: "
                   f"{', '.join(k for k, m in MATERIALS.items() if m.bending_strength_Pa)}).")
@click.option("--layers", default="flat", show_default=True,
              help="flat (printed lying down: root stress along the layers) or edge (standing: "
                   "across them, the material's layer knockdown applies).")
@click.option("--plot", "plot_text", default=None, metavar="FILE",
              help="Write root stress against driving angle to this image file, exactly as "
                   "named (its suffix names the format; its folder must exist).")
@json_option
def strength_command(pair_dir, torque_N_m, spring, body_mass_kg, jump_height_m, stroke_m, material,
                     layers, plot_text, json_out):
    """Root bending stress and safety factor of every tooth of a built pair along its turn.

    PAIR_DIR is a folder written by ``aerotail gears build``.  Lewis' form
    factor is measured on each cut tooth, with Dolan-Broghamer's root
    stress concentration; on each gear the tooth at the pitch point carries
    the whole load at its tip.
    """
    given = [name for name, on in (("--torque", torque_N_m is not None),
                                   ("--spring-from-design", spring)) if on]
    if len(given) != 1:
        fail(None, None, f"give exactly one torque: --torque or --spring-from-design (got "
                         f"{', '.join(given) if given else 'none'})")
    requirement = {"--body-mass": body_mass_kg, "--jump-height": jump_height_m, "--stroke": stroke_m}
    if spring:
        missing = [name for name, value in requirement.items() if value is None]
        if missing:
            fail(missing[0], None, "required with --spring-from-design")
    else:
        extra = [name for name, value in requirement.items() if value is not None]
        if extra:
            fail(extra[0], None, "applies to --spring-from-design only")
    try:
        layers = PrintLayers(layers.strip().lower())
    except ValueError:
        fail("--layers", layers, f"must be one of {', '.join(PrintLayers)}")
    folder = Path(pair_dir)
    try:
        if not (folder / "mesh_check.json").exists():
            fail(None, pair_dir, "is not a pair folder of aerotail gears build (no mesh_check.json)")
    except OSError as exc:  # a name too long
        fail(None, pair_dir, f"cannot be used ({os_reason(exc)})")
    plot_path = plot_target(plot_text) if plot_text is not None else None
    with design_errors(STRENGTH_FIELDS):
        chosen = get_material(material)
        if chosen.bending_strength_Pa is None:
            fail("--material", material, "has no bending strength on record (no data-sheet value "
                                         "was found); rate it in one that has")
        requirements = (JumpRequirements(body_mass_kg, jump_height_m, stroke_m) if spring else None)
        try:
            # The record is input: its design is checked as gears build checks
            # its options (the resolution included) and held to the folder's files.
            pair_record = read_pair_record(folder)
        except RecordFileError as exc:
            fail(None, pair_dir, f"is not a pair to rebuild: {exc}")
        check, design = pair_record.check, pair_record.design
        if not check.meshes:
            fail(None, pair_dir, f"the pair does not mesh ({'; '.join(check.reasons)}); rate a pair "
                                 f"that meshes")
        with progress(json_out) as bar:
            bar.add_task("rebuilding the pair from its design record", total=None)
            built = build_pair(design)
        _check_rebuilt(folder, built, check)
        # The spring unwinds over the pair's whole driving turn (the design's
        # turn for a linear or expression ratio, the table's or the ellipse's own).
        start = float(built.pitch.theta[0])
        turn = float(built.pitch.theta[-1]) - start
        torque = spring_torque(requirements, turn, start) if spring else torque_N_m
        report = pair_strength(built, torque, chosen, layers)
    record = report.to_record()
    record["pair_dir"] = str(folder)
    if plot_path is not None:
        try:
            strength_plot(report, plot_path)
        except OSError as exc:
            fail("--plot", plot_text, f"cannot be written: {os_reason(exc)}")
        record["plot"] = plot_text
    emit(record, json_out, render=_render)
