"""Times the frame optimisation and building the ten rig DIs.

Run: .venv/bin/python benchmarks/bench_drag_inducers.py [--repeats N]

Prints, for one run on this machine: the frame optimisation of the published
limits (first call, with cvxpy's problem construction, and the median of the
later calls), and for each rig design (a..e, styles 1 and 2) the time to
build its part set (frame, film, mould, CFD body, tail, all checked) and to
write it (STLs, design.json; previews timed separately).
"""

from __future__ import annotations

import argparse
import statistics
import tempfile
import time
from pathlib import Path


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=5, help="timed repeats of each step")
    args = parser.parse_args()

    t0 = time.perf_counter()
    from drag_inducers.rig import PUBLISHED_LIMITS, rig_designs
    from drag_inducers.build import build_di_set, preview_parts, write_di_set
    from drag_inducers.optimise import optimise_frames
    from geomtools.render import render_parts
    print(f"imports: {time.perf_counter() - t0:.2f} s")

    t0 = time.perf_counter()
    optimisation = optimise_frames(PUBLISHED_LIMITS)
    first = time.perf_counter() - t0
    later = []
    for _ in range(args.repeats):
        t0 = time.perf_counter()
        optimise_frames(PUBLISHED_LIMITS)
        later.append(time.perf_counter() - t0)
    print(f"frame optimisation, n = 2..8: first call {first * 1e3:.1f} ms, "
          f"median of {args.repeats} later calls {statistics.median(later) * 1e3:.1f} ms")

    designs = rig_designs(optimisation)
    print(f"\n{'design':>6} {'build ms':>9} {'write ms':>9} {'faces':>7}")
    build_total = write_total = 0.0
    with tempfile.TemporaryDirectory() as tmp:
        for item in designs:
            builds = []
            for _ in range(args.repeats):
                t0 = time.perf_counter()
                di_set = build_di_set(item.design)
                builds.append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            write_di_set(di_set, Path(tmp) / item.name, preview=False)
            write = time.perf_counter() - t0
            faces = sum(len(m.faces) for m in di_set.parts.values())
            build = statistics.median(builds)
            build_total += build
            write_total += write
            print(f"{item.name:>6} {build * 1e3:9.1f} {write * 1e3:9.1f} {faces:7d}")
        t0 = time.perf_counter()
        render_parts(preview_parts(di_set), Path(tmp) / "preview.png")
        render = time.perf_counter() - t0
    print(f"{'total':>6} {build_total * 1e3:9.1f} {write_total * 1e3:9.1f}")
    print(f"\none preview render: {render * 1e3:.0f} ms")


if __name__ == "__main__":
    main()
