"""A drag-inducer design, from frame to print-ready STLs and its torque.

Run it from anywhere:

    python examples/di_design.py [OUT]

It takes the three-rib frame of the rig's optimisation, covers it with a dome
film in connection style 2 (the published c.2), writes its parts (frame,
film, mould, the CFD body and the tail; millimetres) with ``design.json``
into OUT (default ``di-design``), and prints the torque two of them make on a
tail spinning at the rig's 150 rad/s, by each model of the spec.
"""

import sys
from pathlib import Path

from drag_inducers.build import DIDesign, build_di_set, write_di_set
from drag_inducers.design_record import DesignRecord
from drag_inducers.films import Arch, FilmDesign, FilmKind
from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import optimise_frames
from drag_inducers.rig import CATALOGUE_CD, PUBLISHED_LIMITS, RIG_OMEGA_RAD_PER_S, RIG_TAIL_RADIUS_M
from drag_inducers.ranking.torque import TorqueModel, tail_torques


def main(out: Path) -> None:
    # The area-optimal frame with three ribs under the rig's limits.
    optimisation = optimise_frames(PUBLISHED_LIMITS)
    frame = next(c for c in optimisation.candidates if c.feasible and c.n_ribs == 3).design()
    design = DIDesign(frame=frame, film=FilmDesign(FilmKind.DOME, Arch.SHORT),
                      style=ConnectionStyle.ALONG_RIB)

    folder = write_di_set(build_di_set(design), out, preview=False)
    record = DesignRecord.from_record(folder)
    print(f"parts in {folder}: {', '.join(sorted(p.name for p in folder.glob('*.stl')))}")
    print(f"frontal area {record.frontal_area_m2 * 1e4:.2f} cm^2, frame mass {record.frame_mass_kg * 1e3:.2f} g")

    # Two DIs on the tail, with the catalogue C_d of a dome (no CFD here).
    cd = CATALOGUE_CD[FilmKind.DOME]
    torques = tail_torques(frame, design.style, cd=cd, omega_rad_per_s=RIG_OMEGA_RAD_PER_S,
                           tail_radius_m=RIG_TAIL_RADIUS_M)
    for model in TorqueModel:
        print(f"{model.words:>24}: {getattr(torques, model.torque_key) * 1e3:6.2f} mN m (C_d {cd:g})")


if __name__ == "__main__":
    main(Path(sys.argv[1]) if len(sys.argv) > 1 else Path("di-design"))
