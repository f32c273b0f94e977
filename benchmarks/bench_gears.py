"""Times generating, checking and exporting the published gear pair.

Run: .venv/bin/python benchmarks/bench_gears.py [--repeat 3]

The published pair: Gr = 1.96 - 0.306 theta, centre distance 3 cm, 20 teeth,
14.5 deg, 6 mm thick, hex bore for a 5.5 mm nut.  Prints the median seconds
of each stage over the repeats (pitch curves, cutting both gears, tooth
checks, the mesh check, both bodies, the STL files, the pictures), with
the sizes that drive them, and the same for the elliptical pair
(e = 0.3, 5 cm, 21 teeth, 20 deg) and a 20-tooth spur gear.
"""

from __future__ import annotations

import argparse
import math
import statistics
import tempfile
import time
from pathlib import Path

from gears.body import BodySpec, Bore, BoreKind
from gears.pair import GearPairDesign, build_pair
from gears.pictures import write_pictures
from gears.rack import RackCutter
from gears.spur import spur_gear
from geomtools.export import write_stl
from geomtools.meshcheck import to_trimesh


def timed(function, *args, **kwargs):
    start = time.perf_counter()
    value = function(*args, **kwargs)
    return value, time.perf_counter() - start


def bench_pair(label: str, design, repeat: int) -> None:
    stages: dict[str, list[float]] = {}

    def note(stage: str, seconds: float) -> None:
        stages.setdefault(stage, []).append(seconds)

    for _ in range(repeat):
        marks = []
        last = [time.perf_counter()]

        def progress(stage, total):
            if stage is not None:
                now = time.perf_counter()
                marks.append((stage, now - last[0]))
                last[0] = now

        built, total = timed(build_pair, design, progress)
        end = time.perf_counter()
        # Stage boundaries reported by build_pair: before cutting (pitch
        # curves), before the mesh check (cutting and tooth checks), the end.
        note("pitch curves", marks[0][1])
        note("cut teeth + tooth checks", marks[1][1])
        note("mesh check", end - last[0])
        note("build_pair total", total)
        bodies, seconds = timed(built.bodies)
        note("bodies (3D)", seconds)
        with tempfile.TemporaryDirectory() as tmp:
            start = time.perf_counter()
            for name, solid in zip(("driving", "driven"), bodies):
                write_stl(to_trimesh(solid), Path(tmp) / f"{name}.stl", unit="mm")
            note("STL export", time.perf_counter() - start)
            _, seconds = timed(write_pictures, built, tmp)
            note("pictures + GIF", seconds)
    record = built.check_record()
    faces = sum(solid.num_tri() for solid in bodies)
    print(f"\n{label}: module {built.cutter.module_m * 1e3:.4g} mm, "
          f"{len(built.driving_teeth)} + {len(built.driven_teeth)} teeth, "
          f"{len(built.mesh.samples)} mesh samples, {faces} triangles, verdict {record['verdict']}")
    for stage, values in stages.items():
        print(f"  {stage:<26} {statistics.median(values):8.3f} s")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3)
    args = parser.parse_args()
    body = BodySpec(6e-3, Bore(BoreKind.HEX, 5.5e-3))
    print(f"median of {args.repeat} runs")
    bench_pair("published pair (1.96 - 0.306 theta, 3 cm, 20 teeth, 14.5 deg)",
               GearPairDesign(0.03, 20, math.radians(14.5), body, g0=1.96, slope_per_rad=0.306),
               args.repeat)
    bench_pair("elliptical pair (e = 0.3, 5 cm, 21 teeth, 20 deg)",
               GearPairDesign(0.05, 21, math.radians(20.0), body, eccentricity=0.3), args.repeat)
    cutter = RackCutter(2e-3, math.radians(20.0))
    times = [timed(spur_gear, 20, cutter)[1] for _ in range(args.repeat)]
    print(f"\nspur gear, 20 teeth, module 2 mm: cut and checked in "
          f"{statistics.median(times):.3f} s")


if __name__ == "__main__":
    main()
