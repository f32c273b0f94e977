"""A non-circular gear pair from a table of gear ratios, checked and written.

Run it from anywhere:

    python examples/gear_pair_from_table.py [OUT]

It writes a ratio table (``theta_rad,ratio``: the ratio Gr = 1 + 0.25 sin(theta)
over a full turn of the driving gear) into OUT (default ``gear-pair``), reads
it back as a user's own table would be read, builds the pair's pitch curves
and teeth (4 cm between the shafts, 24 teeth, 20 degree pressure angle, 6 mm
thick, a 5.5 mm hexagonal bore), checks that the pair meshes through its
working range, and writes the STLs (millimetres), the pitch curves and
``mesh_check.json`` there.
"""

import math
import sys
from pathlib import Path

import numpy as np

from gears.body import BodySpec, Bore, BoreKind
from gears.pair import GearPairDesign, build_pair, write_pair
from gears.pair_record import MeshingRecord
from gears.tables import read_ratio_table


def write_table(path: Path) -> None:
    """41 rows of Gr = 1 + 0.25 sin(theta), theta from 0 to 2 pi."""
    theta = np.linspace(0.0, 2.0 * math.pi, 41)
    rows = "".join(f"{t:.17g},{1.0 + 0.25 * math.sin(t):.17g}\n" for t in theta)
    path.write_text("theta_rad,ratio\n" + rows)


def main(out: Path) -> None:
    out.mkdir(parents=True, exist_ok=True)
    table = out / "ratio.csv"
    write_table(table)
    theta, ratio = read_ratio_table(table)

    design = GearPairDesign(
        centre_distance_m=0.04, teeth=24, pressure_angle_rad=math.radians(20.0),
        body=BodySpec(0.006, Bore(BoreKind.HEX, 0.0055)),
        ratio_table=(tuple(theta), tuple(ratio)))
    pair = build_pair(design)
    write_pair(pair, out, pictures=False)

    check = MeshingRecord.from_record(out / "mesh_check.json")
    print(f"verdict: {check.verdict}; teeth {check.driving_teeth} + {check.driven_teeth}, "
          f"module {check.module_m * 1e3:.3f} mm")
    if check.working_range_rad is not None:
        low, high = (math.degrees(a) for a in check.working_range_rad)
        print(f"drives from {low:.1f} to {high:.1f} deg of the driving gear")
    for reason in check.reasons:
        print(f"does not mesh: {reason}")
    print(f"files in {out}: {', '.join(sorted(check.files.values()))}")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("gear-pair"))
