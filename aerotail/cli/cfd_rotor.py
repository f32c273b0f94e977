"""``aerotail cfd tail-case`` and ``rotor-case``: cases of a rotor spinning in still air.

A design's tail spins about y through its hub (both DIs with frames and
films, rod and hub: its ``rotor.stl``), split into the parts ``di`` and
``rod_hub`` so the torque splits by part; any closed rotor STL centred on
its axis spins as one part, ``rotor``.  Inputs are checked as the tunnel
case's are, and refused in one line naming the option.
"""

from __future__ import annotations

import click

from aerotail.cli._common import OUT_FOLDER, design_errors, emit, fail, json_option, quantity_option
from aerotail.cli.cfd_options import (PathText, claimed_case, count_help, count_type, parse_settings, path_kind,
                                      record_errors)
from cfd_cases.records import RotorRecord
from cfd_cases.rotor import AXIS_VECTORS, RotorSpec, write_rotor_case, write_tail_case
from cfd_cases.spec import is_case_name
from cfd_cases.spec import preset as make_preset
from drag_inducers.design_record import DesignRecord
from geomtools.errors import MeshDefect
from geomtools.export import StlFileError, read_stl
from geomtools.records import RecordFileError

__all__ = ["rotor_case_command", "tail_case_command"]

FIELD_TO_OPTION = {"omega": "--omega", "axis": "--axis", "ref_length_m": "--ref-length", "preset": "--preset",
                   "n_procs": "--np", "name": "--name", "out": "--out", "zone_radius_factor": "--zone-radius",
                   "box_factor": "--box", "zone_gap_factor": "--zone-gap"}


def _common(function):
    options = [
        quantity_option("--omega", "omega_rad_per_s", kind="angular_speed", unit="rad/s", default="150rad/s",
                        show_default=True, help="Spin, right-handed about the axis; negative turns it the "
                                                "other way (|omega| 0.01 to 5000 rad/s)."),
        click.option("--preset", default="ci", show_default=True, help="Mesh preset: ci, standard or accurate."),
        click.option("--set", "settings", multiple=True, metavar="NAME=VALUE",
                     help="Override a preset number (as for cfd case); the zone is refined to wake_level - 1 "
                          "and within half a D of the rotor to wake_level."),
        click.option("--zone-radius", "zone_radius_factor", type=float, default=1.3, show_default=True,
                     help="Radius of the rotating zone, in tip radii (1.05 to 3)."),
        click.option("--zone-gap", "zone_gap_factor", type=float, default=0.5, show_default=True,
                     help="The zone reaches this many D past the rotor at each end along the axis: at least "
                          "two cells of the wake level (0.125 for ci)."),
        click.option("--box", "box_factor", type=float, default=3.0, show_default=True,
                     help="Half the size of the box of still air, in tip radii."),
        click.option("--np", "n_procs", type=count_type("--np"), default=1, show_default=True,
                     help=count_help("--np", "Cores of the solver run.")),
        click.option("--name", default=None, help="Case name (default: the output folder's name)."),
        click.option("--out", "out_dir", type=OUT_FOLDER, required=True,
                     help="Case folder to write: new, empty, or a case folder or another command's "
                          "folder (with --overwrite)."),
        click.option("--overwrite", is_flag=True,
                     help="Replace the case in --out; a folder holding anything but a case is never emptied."),
        json_option,
    ]
    for option in reversed(options):
        function = option(function)
    return function


def _case_name(name, out_dir) -> str:
    if name is None:
        name = out_dir.resolve().name
        if not is_case_name(name):
            fail("--out", str(out_dir), f"the folder's name {name!r} is no case name (letters, digits and ._- "
                                        "only); give --name")
    return name


def _spec_options(name, omega_rad_per_s, preset, settings, zone_radius_factor, zone_gap_factor, box_factor,
                  n_procs) -> tuple[dict, dict]:
    overrides = parse_settings(settings)
    fields = {**FIELD_TO_OPTION, **{k: f"--set {k}" for k in overrides}}
    with design_errors(fields):
        mesh = make_preset(preset, **overrides)
    return ({"name": name, "omega_rad_per_s": omega_rad_per_s, "mesh": mesh, "preset_name": preset,
             "zone_radius_factor": zone_radius_factor, "zone_gap_factor": zone_gap_factor,
             "box_factor": box_factor, "n_procs": n_procs}, fields)


def _emit(out_dir, json_out) -> None:
    with record_errors("--out"):
        record = RotorRecord.from_record(out_dir)
    emit({"case": str(out_dir), **record.inputs, "rotor": record.rotor}, json_out, title=f"rotor case {out_dir}")


@click.command("tail-case")
@click.option("--design", "design_path", type=PathText("file"), required=True,
              help="design.json of a T-frame DI (aerotail di build); its rotor.stl is the tail as it spins.")
@_common
def tail_case_command(design_path, omega_rad_per_s, preset, settings, zone_radius_factor, zone_gap_factor,
                      box_factor, n_procs, name, out_dir, overwrite, json_out):
    """Write an OpenFOAM case of a design's tail spinning in still air (a rotating zone, MRF)."""
    kind = path_kind("--design", design_path)
    if kind == "missing":
        fail("--design", str(design_path), "no such file")
    try:
        design = DesignRecord.from_record(design_path)
    except RecordFileError as exc:
        fail("--design", str(design_path), exc.reason)
    options, fields = _spec_options(_case_name(name, out_dir), omega_rad_per_s, preset, settings,
                                    zone_radius_factor, zone_gap_factor, box_factor, n_procs)
    with design_errors(fields), claimed_case(out_dir, overwrite):
        try:
            write_tail_case(design, options, out_dir, overwrite=overwrite)
        except RecordFileError as exc:
            fail("--design", str(design_path), exc.reason)
        except MeshDefect as exc:
            fail("--design", str(design_path), f"its spinning tail: {exc}")
    _emit(out_dir, json_out)


@click.command("rotor-case")
@click.option("--stl", "stl_path", type=PathText("file"), required=True,
              help="A closed rotor STL (one solid), centred on its axis through the origin.")
@click.option("--stl-unit", type=click.Choice(["mm", "m"]), default="mm", show_default=True,
              help="Unit of --stl's coordinates.")
@click.option("--axis", type=click.Choice(sorted(AXIS_VECTORS)), default="y", show_default=True,
              help="The spin axis, through the origin.")
@quantity_option("--ref-length", "ref_length_m", kind="length", unit="mm", positive=True, default=None,
                 help="Reference length D that the cell sizes are relative to (default: the rotor's extent "
                      "along the axis).")
@_common
def rotor_case_command(stl_path, stl_unit, axis, ref_length_m, omega_rad_per_s, preset, settings,
                       zone_radius_factor, zone_gap_factor, box_factor, n_procs, name, out_dir, overwrite,
                       json_out):
    """Write an OpenFOAM case of any closed rotor spinning in still air (a rotating zone, MRF)."""
    kind = path_kind("--stl", stl_path)
    if kind != "file":
        fail("--stl", str(stl_path), "is a folder, not an STL file" if kind == "folder" else "no such file")
    try:
        body = read_stl(stl_path, stl_unit)
    except StlFileError as exc:
        fail("--stl", str(stl_path), exc.reason)
    if ref_length_m is None:
        index = "xyz".index(axis)
        ref_length_m = float(body.bounds[1, index] - body.bounds[0, index])
    options, fields = _spec_options(_case_name(name, out_dir), omega_rad_per_s, preset, settings,
                                    zone_radius_factor, zone_gap_factor, box_factor, n_procs)
    with design_errors(fields), claimed_case(out_dir, overwrite):
        try:
            write_rotor_case(RotorSpec(ref_length_m=ref_length_m, axis=axis, **options), body, out_dir,
                             overwrite=overwrite)
        except MeshDefect as exc:
            fail("--stl", str(stl_path), str(exc))
    _emit(out_dir, json_out)
