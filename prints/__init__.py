"""Print-ready part sets and printability checks.

From a study's designs to files a printer takes: the part set (``partset``:
DI frames, film moulds and tails, gear bodies, a spur pinion and rack, each
laid flat by ``orient``) in a material of :mod:`geomtools.materials`,
printer profiles with their PrusaSlicer configuration (``printers``), the checks
(``checks``: mesh, bed, wall thickness by ``walls``), the real slice
(``slicer``: PrusaSlicer's command line) and the record of it all
(``manifest``: STLs in millimetres, G-code, ``manifest.json``).

The public surface is listed in ``__all__``; names are loaded on first use,
so that importing the package does not pay for the geometry or for VTK.
"""

from geomtools.lazy import lazy_public

_PUBLIC = {
    "PrinterProfile": "printers",
    "PRINTERS": "printers",
    "get_printer": "printers",
    "Placement": "orient",
    "orient_flat": "orient",
    "place_on_bed": "orient",
    "WallEstimate": "walls",
    "wall_thickness": "walls",
    "PrintCheck": "checks",
    "check_printable": "checks",
    "min_wall_for": "checks",
    "SliceFailed": "slicer",
    "SliceResult": "slicer",
    "find_slicer": "slicer",
    "slicer_version": "slicer",
    "slice_stl": "slicer",
    "PrintPart": "partset",
    "make_part": "partset",
    "di_design_for": "partset",
    "di_parts": "partset",
    "gear_design_for": "partset",
    "gear_parts": "partset",
    "spur_rack_parts": "partset",
    "write_prints": "manifest",
    "read_manifest": "manifest",
}

__all__, __getattr__ = lazy_public(__name__, _PUBLIC)
