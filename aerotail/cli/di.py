"""``aerotail di``: build drag inducers and catalogue shapes, their torque and flow speed."""

from __future__ import annotations

import dataclasses
import math

import click
from rich.console import Console
from rich.table import Table

from aerotail.cli._common import (OUT_FOLDER, PROG, claimed, design_errors, emit, fail, json_option, overwrite_option,
                                  progress)
from aerotail.cli._common import formats_option, quantity_option
from aerotail.cli.di_search import search_command
from aerotail.cli.di_torque import frame_options, torque_command
from drag_inducers.budget import max_frame_length_m, required_speed_m_per_s
from drag_inducers.build import (
    DI_SET_FORMATS,
    DI_SET_OUTPUT,
    SHAPE_SET_FORMATS,
    SHAPE_SET_OUTPUT,
    DIDesign,
    ShapeDesign,
    build_di_set,
    build_shape_set,
    write_di_set,
    write_shape_set,
)
from drag_inducers.catalogue import SHAPES
from drag_inducers.films import FilmDesign, FilmKind
from drag_inducers.frame import FrameDesign
from drag_inducers.limits import MAX_ROD_SEGMENTS, MAX_SHAPE_SEGMENTS, MIN_SHAPE_SEGMENTS
from drag_inducers.parts import TailDesign
from geomtools.air import RHO_AIR_KG_PER_M3
from geomtools.materials import Material, get_material
from geomtools.formats import DEFAULT_FORMATS
from geomtools.records import read_json
from geomtools.validate import MAX_CD

__all__ = ["di_group"]

#: Design-record field -> the option that sets it.
FIELD_TO_OPTION = {
    "n_ribs": "--ribs",
    "rim_m": "--rim",
    "frame_length_m": "--frame-length",
    "section_diameter_m": "--section-diameter",
    "film": "--film",
    "arch": "--arch",
    "film_thickness_m": "--film-thickness",
    "dome_depth_m": "--dome-depth",
    "segments": "--segments",
    "style": "--style",
    "tail_radius_m": "--tail-radius",
    "rod_diameter_m": "--rod-diameter",
    "shaft_diameter_m": "--shaft-diameter",
    "hub_diameter_m": "--hub-diameter",
    "material": "--material",
    "density_kg_per_m3": "--density",
    "shape": "NAME",
    "perimeter_m": "--perimeter",
    "torque_Nm": "--torque",
    "cd": "--cd",
    "area_m2": "--area",
    "lever_arm_m": "--lever-arm",
    "rho_kg_per_m3": "--rho",
    "balancer_mass_kg": "--balancer-mass",
    "fraction": "--fraction",
    "section_area_m2": "--section-diameter",
}


@click.group("di")
def di_group():
    """Drag-inducer geometry, rotating-tail torque and the flow speed a DI needs."""


di_group.add_command(torque_command)
di_group.add_command(search_command)


#: The film shell thickness, an option of both a T-frame DI and a catalogue shape.
film_thickness_option = quantity_option(
    "--film-thickness", "film_thickness_m", kind="length", unit="mm", positive=True, default="1mm",
    show_default=True, help="Film shell thickness.")


def _material(material: str, density_kg_per_m3: float | None) -> Material:
    """The preset ``material``, with its density replaced when one is given."""
    preset = get_material(material)
    if density_kg_per_m3 is None:
        return preset
    return dataclasses.replace(preset, name=f"{preset.name} (density given)", density_kg_per_m3=density_kg_per_m3)


def _lay_flat(material):
    """The print package's bed rule (``prints.make_part``) for a part's 3MF,
    on the bed of ``material``'s printer."""
    def lay(mesh, name):
        from prints.partset import make_part

        return make_part(name, "part", mesh, material).mesh
    return lay


def _written(out_dir, record: dict, formats) -> dict:
    """The set's record, with the files beside the STLs (``formats`` and
    ``part_files``, as ``design.json`` has them) when any were asked for."""
    if formats == DEFAULT_FORMATS:
        return record
    written = read_json(out_dir / "design.json")
    return {**record, "formats": written["formats"], "part_files": written["part_files"]}


def _render_set(console: Console, record: dict) -> None:
    design = record["design"]
    table = Table(title=f"DI part set in {record['out_dir']}")
    table.add_column("quantity")
    table.add_column("value", justify="right")
    table.add_column("unit")
    rows = [("frontal area", design["frontal_area_m2"] * 1e4, "cm^2"),
            ("reference length (CFD)", design["reference_length_m"] * 1e3, "mm")]
    if "frame_mass_kg" in design:
        rows += [("frame volume (mesh)", design["frame_volume_m3"] * 1e9, "mm^3"),
                 ("frame mass", design["frame_mass_kg"] * 1e3, "g")]
    budget = design.get("frame_mass_budget")
    if budget is not None:
        rows += [("frame mass budget (m0 N)", budget["frame_mass_budget_kg"] * 1e3, "g"),
                 ("frame against the budget", _against(budget), "")]
    if "radial_extent_m" in design:
        inner, outer = design["radial_extent_m"]
        rows += [("radial extent on the tail", f"{inner * 100:.3g} .. {outer * 100:.3g}", "cm")]
    rows.append(("film volume", design["film_volume_m3"] * 1e9, "mm^3"))
    for name, value, unit in rows:
        table.add_row(name, value if isinstance(value, str) else f"{value:.4g}", unit)
    console.print(table)
    files = Table(title=f"files (STL in {design['stl_unit']})")
    files.add_column("part")
    files.add_column("file")
    files.add_column("volume mm^3", justify="right")
    files.add_column("faces", justify="right")
    for name, info in design["files"].items():
        files.add_row(name, info["file"], f"{info['volume_m3'] * 1e9:.1f}", str(info["faces"]))
    console.print(files)
    others = [f for f in design.get("part_files", []) if f["format"] != "stl"]
    if others:
        extra = Table(title="files beside the STLs (mm)")
        for column in ("file", "part", "format", "checked"):
            extra.add_column(column)
        for f in others:
            if f["format"] == "step":
                checked = (f"OCCT valid, {f['solids']} solid, volume {f['volume_gap'] * 100:+.3f} % of STL + "
                           f"facet deficit")
            elif f["format"] == "dxf":
                checked = f"{f['points_out']} points within {f['tolerance_m'] * 1e6:g} um"
            else:
                checked = "laid flat, one named object"
            extra.add_row(f["file"], f.get("part", ""), f["format"], checked)
        console.print(extra)


@di_group.command("build")
@frame_options
@click.option("--film", default=FilmKind.SEMI_CYLINDER.value, show_default=True,
              help=f"Film: {FilmKind.SEMI_CYLINDER} (two-rib frames), {FilmKind.DOME} or {FilmKind.FLAT}.")
@click.option("--arch", default=None,
              help="Semi-cylinder only: arches on the short edges (configuration a, the default) or the "
                   "long ones (b).")
@film_thickness_option
@quantity_option("--dome-depth", "dome_depth_m", kind="length", unit="cm", positive=True, default=None,
                 help="Dome only: its depth, up to the frame length (default: radius of the circle of "
                      "the frontal area).")
@click.option("--style", default="2", show_default=True,
              help="Connection style: 1 (tail between two T shapes) or 2 (tail along one T).")
@quantity_option("--tail-radius", "tail_radius_m", kind="length", unit="cm", positive=True,
                 default="5cm", show_default=True, help="Tail half-length L, axis to DI centre.")
@quantity_option("--rod-diameter", "rod_diameter_m", kind="length", unit="mm", positive=True,
                 default="3mm", show_default=True, help="Tail rod diameter.")
@quantity_option("--shaft-diameter", "shaft_diameter_m", kind="length", unit="mm", positive=True,
                 default="1.5mm", show_default=True, help="Motor shaft bore in the hub.")
@click.option("--material", default="tough-2000", show_default=True,
              help="Frame material: tough-2000, pla, petg or abs.")
@quantity_option("--density", "density_kg_per_m3", kind="density", unit="g/cm3", positive=True,
                 default=None, help="Frame material density (overrides --material's).")
@click.option("--segments", type=int, default=24, show_default=True,
              help=f"Facets round a rod, 8 to {MAX_ROD_SEGMENTS}.")
@quantity_option("--balancer-mass", "balancer_mass_kg", kind="mass", unit="g", positive=True, default=None,
                 example="5g", help="With --fraction: the frame's mass budget m0 N, as 'aerotail frame budget' "
                                    "takes it; the frame's mass is stated against it (a warning when over).")
@quantity_option("--fraction", "fraction", kind="dimensionless", unit="1", positive=True, default=None,
                 example="0.1", help="With --balancer-mass: the share N of it one frame may weigh, in (0, 1].")
@click.option("--no-preview", is_flag=True, help="Skip the rendered preview.png.")
@formats_option(DI_SET_FORMATS, "step, a B-rep solid of every part; dxf, frame.dxf (the frame's plan view "
                                "and the film's opening); 3mf, the frame, mould and tail laid flat for a slicer")
@click.option("--out", "out_dir", type=OUT_FOLDER, required=True,
              help="Folder for the part set: new, empty, or an earlier T-frame part set's (its design.json).")
@overwrite_option
@json_option
def build_command(n_ribs, rim_m, frame_length_m, section_diameter_m, film, arch, film_thickness_m,
                  dome_depth_m, style, tail_radius_m, rod_diameter_m, shaft_diameter_m, material,
                  density_kg_per_m3, balancer_mass_kg, fraction, segments, no_preview, formats, out_dir, overwrite,
                  json_out):
    """Build a T-frame DI: frame, film, mould, CFD body, tail, spinning tail, design.json and preview.png."""
    if (balancer_mass_kg is None) != (fraction is None):
        fail("--fraction" if fraction is None else "--balancer-mass", None,
             "the frame's mass budget needs both --balancer-mass and --fraction")
    if not 8 <= segments <= MAX_ROD_SEGMENTS:
        fail("--segments", segments, f"must be from 8 to {MAX_ROD_SEGMENTS}")
    if arch is not None and str(film).strip().lower() != FilmKind.SEMI_CYLINDER:
        fail("--arch", arch, f"applies to a semi-cylinder film only, not to --film {film}")
    with design_errors(FIELD_TO_OPTION):
        design = DIDesign(
            frame=FrameDesign(n_ribs, rim_m, frame_length_m, section_diameter_m),
            film=FilmDesign(film, arch or "short", film_thickness_m, dome_depth_m),
            style=style,
            tail=TailDesign(tail_radius_m=tail_radius_m, rod_diameter_m=rod_diameter_m,
                            shaft_diameter_m=shaft_diameter_m),
            material=_material(material, density_kg_per_m3),
            segments=segments,
        )
        # The budget's model, checked before any work: l <= m0 N / (a0 rho).
        allowed_m = None if fraction is None else max_frame_length_m(
            balancer_mass_kg, fraction, math.pi * section_diameter_m ** 2 / 4.0, design.material.density_kg_per_m3)
    with claimed(out_dir, DI_SET_OUTPUT, overwrite), progress(json_out) as bar:
        task = bar.add_task("building the DI part set", total=None)
        di_set = build_di_set(design)
        if allowed_m is not None:
            budget = mass_budget(di_set.record, balancer_mass_kg, fraction, allowed_m)
            di_set = dataclasses.replace(di_set, record={**di_set.record, "frame_mass_budget": budget})
        bar.update(task, description="writing " + ", ".join(f.value.upper() for f in formats) + " and the preview")
        write_di_set(di_set, out_dir, preview=not no_preview, formats=formats, lay_flat=_lay_flat(design.material))
    if allowed_m is not None and budget["over"]:
        click.echo(f"{PROG}: warning: {budget_line(budget)}", err=True)
    emit({"out_dir": str(out_dir), "design": _written(out_dir, di_set.record, formats)}, json_out, render=_render_set)


def mass_budget(record: dict, balancer_mass_kg: float, fraction: float, allowed_m: float) -> dict:
    """The frame's mass against the budget ``m0 N`` (``aerotail frame budget``), for the record.

    The frame weighs its printed mesh (``frame_mass_kg``: bores, joints and
    sockets included); the budget's own model, a uniform section along the
    centre line, gives ``frame_mass_centreline_kg`` and the longest centre
    line ``allowed_m`` the budget allows.
    """
    budget_kg = balancer_mass_kg * fraction
    mass_kg = record["frame_mass_kg"]
    return {"balancer_mass_kg": balancer_mass_kg, "fraction": fraction, "frame_mass_budget_kg": budget_kg,
            "frame_mass_kg": mass_kg, "frame_mass_centreline_kg": record["frame_mass_centreline_kg"],
            "excess": mass_kg / budget_kg - 1.0, "over": bool(mass_kg > budget_kg),
            "frame_length_m": record["frame_length_m"], "max_frame_length_m": allowed_m}


def _against(budget: dict) -> str:
    """``40 % over`` or ``10 % under``: how the frame stands against its budget."""
    excess = budget["excess"]
    return f"{excess * 100:.0f} % over" if budget["over"] else f"{-excess * 100:.0f} % under"


def budget_line(budget: dict) -> str:
    """``frame 0.70 g, 40 % over the 0.50 g budget (5 g balancer x 10 %); ...`` in one line."""
    return (f"frame {budget['frame_mass_kg'] * 1e3:.2f} g, {_against(budget)} the "
            f"{budget['frame_mass_budget_kg'] * 1e3:.2f} g budget ({budget['balancer_mass_kg'] * 1e3:.4g} g "
            f"balancer x {budget['fraction'] * 100:.4g} %); the "
            f"budget's centre-line model weighs {budget['frame_mass_centreline_kg'] * 1e3:.2f} g for the "
            f"{budget['frame_length_m'] * 100:.4g} cm frame and allows {budget['max_frame_length_m'] * 100:.4g} cm "
            f"(aerotail frame budget)")


@di_group.command("shape")
@click.argument("name")
@quantity_option("--perimeter", "perimeter_m", kind="length", unit="cm", positive=True,
                 default="12cm", show_default=True, help="Opening perimeter.")
@film_thickness_option
@quantity_option("--section-diameter", "section_diameter_m", kind="length", unit="mm", positive=True,
                 default="2mm", show_default=True, help="Round section of the rim ring (frame.stl).")
@click.option("--set", "settings", multiple=True, metavar="PARAM=VALUE",
              help="Shape parameter ('aerotail di shape list' lists each shape's); repeatable.")
@click.option("--segments", type=int, default=64, show_default=True,
              help=f"Facets of a full circle: a multiple of 4 from {MIN_SHAPE_SEGMENTS} to {MAX_SHAPE_SEGMENTS}.")
@click.option("--no-preview", is_flag=True, help="Skip the rendered preview.png.")
@formats_option(SHAPE_SET_FORMATS, "step, a B-rep solid of every part; dxf, frame.dxf (the rim ring and the "
                                   "opening); 3mf, the rim ring and mould laid flat on a PLA printer's bed")
@click.option("--out", "out_dir", type=OUT_FOLDER, default=None,
              help="Folder for the part set (required unless NAME is 'list'): new, empty, or an "
                   "earlier shape part set's.")
@overwrite_option
@json_option
def shape_command(name, perimeter_m, film_thickness_m, section_diameter_m, settings, segments,
                  no_preview, formats, out_dir, overwrite, json_out):
    """Build a shape of the exploratory catalogue (NAME 'list' lists them)."""
    if name == "list":
        shapes = [{"name": s.name, "description": s.description,
                   "published_area_cm2": s.published_area_cm2,
                   "parameters": [{"name": p.name, "default": p.default, "unit": p.unit, "doc": p.doc}
                                  for p in s.parameters]} for s in SHAPES.values()]
        emit({"shapes": shapes}, json_out, render=_render_shape_list)
        return
    if out_dir is None:
        fail("--out", None, "a folder is required to build a shape")
    params = {}
    for item in settings:
        key, sep, value = item.partition("=")
        if not sep or not key:
            fail("--set", item, "expected PARAM=VALUE")
        try:
            params[key.strip().replace("-", "_")] = float(value)
        except ValueError:
            params[key.strip().replace("-", "_")] = value.strip()
    with design_errors({**FIELD_TO_OPTION, **{k: f"--set {k}" for k in params}}):
        design = ShapeDesign(name, perimeter_m, film_thickness_m, section_diameter_m, params, segments)
        with claimed(out_dir, SHAPE_SET_OUTPUT, overwrite):
            shape_set = build_shape_set(design)
            write_shape_set(shape_set, out_dir, preview=not no_preview, formats=formats, lay_flat=_lay_flat("pla"))
    emit({"out_dir": str(out_dir), "design": _written(out_dir, shape_set.record, formats)}, json_out, render=_render_set)


def _render_shape_list(console: Console, record: dict) -> None:
    table = Table(title="exploratory catalogue (areas at 12 cm perimeter; plate at 8 cm)")
    table.add_column("name")
    table.add_column("A cm^2", justify="right")
    table.add_column("parameters (default)")
    table.add_column("description")
    for shape in record["shapes"]:
        params = ", ".join(f"{p['name']}={p['default']}{p['unit']}" for p in shape["parameters"])
        area = shape["published_area_cm2"]
        table.add_row(shape["name"], "" if area is None else f"{area:.2f}", params, shape["description"])
    console.print(table)


@di_group.command("speed")
@quantity_option("--torque", "torque_Nm", kind="torque", unit="mNm", positive=True, required=True,
                 help="Required righting torque.")
@quantity_option("--cd", "cd", kind="dimensionless", unit="", positive=True, required=True,
                 maximum=MAX_CD,
                 help="Drag coefficient.")
@quantity_option("--area", "area_m2", kind="area", unit="cm2", positive=True, required=True,
                 help="Frontal area of the DI.")
@quantity_option("--lever-arm", "lever_arm_m", kind="length", unit="cm", positive=True, required=True,
                 help="Lever arm of the drag.")
@quantity_option("--rho", "rho_kg_per_m3", kind="density", unit="kg/m3", positive=True,
                 default=f"{RHO_AIR_KG_PER_M3:g}kg/m3", show_default=True, help="Air density.")
@json_option
def speed_command(torque_Nm, cd, area_m2, lever_arm_m, rho_kg_per_m3, json_out):
    """Flow speed at which one DI's drag gives a required torque (point model)."""
    with design_errors(FIELD_TO_OPTION):
        speed = required_speed_m_per_s(torque_Nm, cd, area_m2, lever_arm_m, rho_kg_per_m3)
    emit({"torque_Nm": torque_Nm, "cd": cd, "area_m2": area_m2, "lever_arm_m": lever_arm_m,
          "rho_kg_per_m3": rho_kg_per_m3, "speed_m_per_s": speed}, json_out, title="required flow speed")
