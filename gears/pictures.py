"""Pictures of a built pair: the pair, its ratio, its output torque, and an animation.

- ``pair.png``: both bodies posed at ``theta = 0`` with their pitch curves,
  centres, the line of centres, and undercut or pointed teeth marked;
- ``ratio.png``: ratio ``Gr = d phi / d theta`` and mechanical advantage
  ``1 / Gr`` against the driving angle, with the working range shaded;
- ``torque.png``: output torque of a torsion spring fully charged at
  ``theta = 0`` and unwinding linearly to zero at the end of the domain,
  ``T_out = T_spring / Gr``, against the spring's own torque (spec section 4);
- ``animation.gif``: the pair turning through its working range.
"""

from __future__ import annotations

import math
from io import BytesIO
from pathlib import Path

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.patches import Polygon
from PIL import Image

from gears.teeth import single_contour
from geomtools.atomic import atomic_write_bytes

__all__ = ["ANIMATION_FRAMES", "write_pictures"]

#: Frames of the animation over the working range.
ANIMATION_FRAMES = 48
#: The animation's outlines are simplified to this, m: invisible at its
#: size, and the frames draw fast.
ANIMATION_SIMPLIFY_M = 2e-6

_DRIVING = "#4c72b0"
_DRIVEN = "#dd8452"


def _save(figure: Figure, path: Path, dpi: int = 110) -> None:
    buffer = BytesIO()
    figure.savefig(buffer, format="png", dpi=dpi)
    atomic_write_bytes(path, buffer.getvalue())


def _draw_pair(axes, built, theta: float, marks: bool) -> None:
    drive, driven = built.pose(theta)
    axes.add_patch(Polygon(drive * 1e3, closed=True, facecolor=_DRIVING, edgecolor="black",
                           linewidth=0.4, alpha=0.85, label="driving"))
    axes.add_patch(Polygon(driven * 1e3, closed=True, facecolor=_DRIVEN, edgecolor="black",
                           linewidth=0.4, alpha=0.85, label="driven"))
    a = built.pitch.centre_distance_m
    for centre in ((0.0, 0.0), (a * 1e3, 0.0)):
        axes.plot(*centre, marker="+", color="black", markersize=8)
    if marks:
        pitch = built.pitch
        c1 = pitch.driving_curve()
        c2 = pitch.driven_curve() + np.array([a, 0.0])
        axes.plot(c1[:, 0] * 1e3, c1[:, 1] * 1e3, color="white", linewidth=0.6, linestyle="--")
        axes.plot(c2[:, 0] * 1e3, c2[:, 1] * 1e3, color="white", linewidth=0.6, linestyle="--")
        axes.plot([0.0, a * 1e3], [0.0, 0.0], color="grey", linewidth=0.5)
        for reports, curve, offset, label in (
                (built.driving_teeth, built.driving.curve, 0.0, "driving"),
                (built.driven_teeth, built.driven.curve, a, "driven")):
            bad = [r for r in reports if r.undercut or r.pointed]
            if bad:
                where = curve.frame(np.array([r.centre_s_m for r in bad]))[0]
                colours = ["red" if r.pointed else "gold" for r in bad]
                axes.scatter((where[:, 0] + offset) * 1e3, where[:, 1] * 1e3, s=10, c=colours,
                             zorder=5)
    axes.set_aspect("equal")
    axes.autoscale_view()


def _pair_picture(built, path: Path) -> None:
    figure = Figure(figsize=(8, 5.5), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots()
    _draw_pair(axes, built, 0.0, marks=True)
    record = built.check_record()
    wr = record["working_range_rad"]
    span = "none" if wr is None else f"{math.degrees(wr[0]):.1f} to {math.degrees(wr[1]):.1f} deg"
    axes.set_title(f"{record['verdict']}: working range {span}; module "
                   f"{built.cutter.module_m * 1e3:.3g} mm, "
                   f"{math.degrees(built.cutter.pressure_angle_rad):.3g} deg\n"
                   f"dashed: pitch curves; dots: undercut (yellow) and pointed (red) teeth",
                   fontsize="small")
    axes.set_xlabel("x (mm)")
    axes.set_ylabel("y (mm)")
    axes.legend(loc="upper right", fontsize="small")
    _save(figure, path)


def _shade(axes, built) -> None:
    wr = built.mesh.working_range_rad
    if wr is not None:
        axes.axvspan(math.degrees(wr[0]), math.degrees(wr[1]), color="green", alpha=0.08,
                     label="working range")


def _ratio_picture(built, path: Path) -> None:
    pitch = built.pitch
    theta_deg = np.degrees(pitch.theta)
    figure = Figure(figsize=(8, 4.5), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots()
    axes.plot(theta_deg, pitch.ratio, color=_DRIVING, label="ratio Gr = dphi/dtheta")
    axes.plot(theta_deg, 1.0 / pitch.ratio, color=_DRIVEN, label="mechanical advantage 1/Gr")
    _shade(axes, built)
    axes.set_yscale("log")
    axes.set_xlabel("driving angle theta (deg)")
    axes.set_ylabel("ratio, mechanical advantage")
    axes.grid(alpha=0.3, which="both")
    axes.legend(fontsize="small")
    _save(figure, path)


def _torque_picture(built, path: Path) -> None:
    pitch = built.pitch
    theta = pitch.theta
    span = theta[-1] - theta[0]
    spring = 1.0 - (theta - theta[0]) / span
    figure = Figure(figsize=(8, 4.5), layout="constrained")
    FigureCanvasAgg(figure)
    axes = figure.subplots()
    axes.plot(np.degrees(theta), spring, color="grey", linestyle="--",
              label="spring torque T_spring / T_full (linear unwinding)")
    axes.plot(np.degrees(theta), spring / pitch.ratio, color=_DRIVING,
              label="output torque T_out / T_full = (T_spring / T_full) / Gr")
    _shade(axes, built)
    axes.set_xlabel("driving angle theta (deg)")
    axes.set_ylabel("torque over the full spring torque")
    top = float(np.max((spring / pitch.ratio)[: max(2, int(0.98 * len(theta)))]))
    axes.set_ylim(0.0, max(1.05, 1.1 * top))
    axes.grid(alpha=0.3)
    axes.legend(fontsize="small")
    _save(figure, path)


def _animation(built, path: Path, progress=None) -> None:
    wr = built.mesh.working_range_rad
    if wr is None:
        return
    angles = np.linspace(wr[0], wr[1], ANIMATION_FRAMES)
    a = built.pitch.centre_distance_m
    # Outlines simplified (ANIMATION_SIMPLIFY_M); each frame turns the
    # arrays rather than the solids.
    drive = single_contour(built.driving_outline.simplify(ANIMATION_SIMPLIFY_M), "driving gear") * 1e3
    driven = single_contour(built.driven_outline.simplify(ANIMATION_SIMPLIFY_M), "driven gear") * 1e3
    reach = float(np.max(np.hypot(*drive.T)))
    reach2 = float(np.max(np.hypot(*driven.T)))
    figure = Figure(figsize=(5.2, 3.4), layout="constrained")
    canvas = FigureCanvasAgg(figure)
    axes = figure.subplots()
    patch1 = axes.add_patch(Polygon(drive, closed=True, facecolor=_DRIVING, edgecolor="black",
                                    linewidth=0.4))
    patch2 = axes.add_patch(Polygon(driven, closed=True, facecolor=_DRIVEN, edgecolor="black",
                                    linewidth=0.4))
    for centre in ((0.0, 0.0), (a * 1e3, 0.0)):
        axes.plot(*centre, marker="+", color="black", markersize=8)
    axes.set_xlim(-reach - 1, a * 1e3 + reach2 + 1)
    axes.set_ylim(-max(reach, reach2) - 1, max(reach, reach2) + 1)
    axes.set_aspect("equal")
    axes.set_axis_off()
    title = axes.set_title("", fontsize="small")
    frames = []
    for theta in angles:
        phi = float(built.phi_of(theta))
        patch1.set_xy(_turned(drive, theta))
        patch2.set_xy(_turned(driven, -phi) + np.array([a * 1e3, 0.0]))
        title.set_text(f"theta = {math.degrees(theta):.0f} deg")
        canvas.draw()
        frames.append(Image.fromarray(np.asarray(canvas.buffer_rgba())[..., :3]).convert(
            "P", palette=Image.Palette.ADAPTIVE, colors=64))
        if progress:
            progress(None, 1)
    buffer = BytesIO()
    frames[0].save(buffer, format="GIF", save_all=True, append_images=frames[1:], duration=80,
                   loop=0)
    atomic_write_bytes(path, buffer.getvalue())


def _turned(points: np.ndarray, angle_rad: float) -> np.ndarray:
    c, s = math.cos(angle_rad), math.sin(angle_rad)
    return points @ np.array([[c, s], [-s, c]])


def write_pictures(built, out_dir, progress=None) -> dict:
    """Write the four pictures into ``out_dir``; returns ``{name: file}``."""
    out = Path(out_dir)
    files = {}
    _pair_picture(built, out / "pair.png")
    files["pair_picture"] = "pair.png"
    _ratio_picture(built, out / "ratio.png")
    files["ratio_picture"] = "ratio.png"
    _torque_picture(built, out / "torque.png")
    files["torque_picture"] = "torque.png"
    if built.mesh.working_range_rad is not None:
        if progress:
            progress("animating", ANIMATION_FRAMES)
        _animation(built, out / "animation.gif", progress)
        files["animation"] = "animation.gif"
    return files
