"""An OpenFOAM wind-tunnel case of a catalogue shape, and (with --run) its C_d.

Run it from anywhere:

    python examples/cfd_case_of_shape.py [OUT] [--run]

It builds the hemispherical cup of the exploratory catalogue at 12 cm opening
perimeter (film 1 mm thick), writes its parts into ``OUT/shape`` (default OUT
``cfd-shape``) and a complete case of it, on the ``ci`` mesh at 16 m/s, into
``OUT/case``.  With ``--run`` and OpenFOAM on PATH it also meshes and solves
the case (a few minutes on two cores) and prints the drag coefficient the
forces give; the published uniform-flow value of the cup is about 1.43.
"""

import sys
from pathlib import Path

from cfd_cases.results import case_result
from cfd_cases.runner import run_case
from cfd_cases.spec import CfdCaseSpec, preset
from cfd_cases.writer import write_case
from drag_inducers.build import ShapeDesign, build_shape_set, write_shape_set
from drag_inducers.design_record import DesignRecord


def main(out: Path, run: bool) -> None:
    shape = write_shape_set(build_shape_set(ShapeDesign("hemisphere", perimeter_m=0.12)), out / "shape",
                            preview=False)
    design = DesignRecord.from_record(shape)
    spec = CfdCaseSpec(name="hemisphere", frontal_area_m2=design.reference_area_m2,
                       ref_length_m=design.reference_length_m, speed_m_per_s=16.0, mesh=preset("ci"),
                       preset_name="ci", n_procs=2, design=design.record)
    case = write_case(spec, design.read_body(), out / "case", overwrite=True)
    print(f"case written: {case} (A = {spec.frontal_area_m2 * 1e4:.2f} cm^2, D = "
          f"{spec.ref_length_m * 100:.2f} cm)")
    if not run:
        print(f"run it with: aerotail cfd run {case}")
        return
    outcome = run_case(case)
    result = case_result(case)
    print(f"{outcome.status} after {outcome.wall_time_s:.0f} s; C_d = {result.get('cd')}")


if __name__ == "__main__":
    args = [a for a in sys.argv[1:] if a != "--run"]
    main(Path(args[0]) if args else Path("cfd-shape"), run="--run" in sys.argv[1:])
