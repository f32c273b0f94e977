"""Films over a T frame: semi-cylinder, dome and flat (spec, drag_inducers section 4).

Constructions, all in the DI's own frame (rib 0 along +x, opening at z = 0,
bulging to +z):

- ``semi-cylinder`` (two-rib frames only): a half cylinder over the 2a x b
  rectangle, closed at both ends.  Arch ``short``, configuration (a): the
  arches stand on the short edges, the rim segments, so the arch diameter is
  b and the axis runs along the ribs (x), 2a long.  Arch ``long``,
  configuration (b): the arches stand on the long edges, diameter 2a, axis
  along the rims (y), b long.  Depth is the arch radius.
- ``dome``: a closed arched dome over the frame polygon.  With g(p) the
  polygon's gauge (g = 1 on the outline, 0 at the centre; the outline scaled
  by s has g = s), the outer surface is z = H sqrt(1 - g^2): every outline
  scaled by s = cos(phi) is lifted to H sin(phi).  Over a circle this is a
  half ellipsoid of depth H, a hemisphere when H is the radius.  The default
  depth is the radius of the circle of equal area, sqrt(A / pi).  The inner
  surface is the same construction over the outline offset inward by the
  film thickness t, with depth H - t, so the wall is t thick at the rim and
  at the top.
- ``flat``: the polygon as a plate t thick, centred on the frame's plane.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from enum import StrEnum

import numpy as np

from drag_inducers.cups import ArchForm, Cup, DomeForm, PlateForm, half_disc_yz
from drag_inducers.frame import FrameDesign
from geomtools import profiles
from geomtools.errors import InvalidDesign
from geomtools.validate import require_count, require_positive
from geomtools.solids import extrude, extrude_along_x, offset_polygon, placed, ring_solid, rotation_z


class _Choice(StrEnum):
    """A discrete option spelt as a string at the edges (CLI, records)."""

    @classmethod
    def parse(cls, value):
        """The member spelt ``value``; ``InvalidDesign(cls.FIELD)`` listing the choices otherwise."""
        try:
            return cls(str(value))
        except ValueError:
            raise InvalidDesign(cls.FIELD, f"unknown {cls.FIELD} {value!r}; choose one of "
                                + ", ".join(k.value for k in cls)) from None


class FilmKind(_Choice):
    SEMI_CYLINDER = "semi-cylinder"
    DOME = "dome"
    FLAT = "flat"


class Arch(_Choice):
    SHORT = "short"
    LONG = "long"


FilmKind.FIELD = "film"
Arch.FIELD = "arch"


#: Smallest and largest arch depth over half-width of a semi-cylinder film:
#: from a third of a half circle's depth (a shallow arch still well above
#: twice the film's thickness on the rig's frames) to one and a half.
ARCH_DEPTH_RATIO_RANGE = (0.35, 1.5)
#: Fewest and most facets of a half circle (arch) or rings of a dome a film may have.
MIN_FILM_SEGMENTS = 8
MAX_FILM_SEGMENTS = 512


@dataclass(frozen=True)
class FilmDesign:
    """The film over a frame.

    Parameters
    ----------
    kind : FilmKind
    arch : Arch
        Semi-cylinder only: which edges the arches stand on.
    thickness_m : float
        Shell thickness (1 mm for CFD, spec section 4).
    dome_depth_m : float or None
        Dome only; None for sqrt(A / pi).
    segments : int
        Facets of a half circle (arches) or rings of a dome.
    arch_depth_ratio : float
        Semi-cylinder only: the arch's depth over its half-width, 1 for a
        half circle (the published films), below 1 a flatter and above 1 a
        deeper half ellipse; from :data:`ARCH_DEPTH_RATIO_RANGE`.
    """

    kind: FilmKind
    arch: Arch = Arch.SHORT
    thickness_m: float = 0.001
    dome_depth_m: float | None = None
    segments: int = 48
    arch_depth_ratio: float = 1.0

    def __post_init__(self):
        object.__setattr__(self, "kind", FilmKind.parse(self.kind))
        object.__setattr__(self, "arch", Arch.parse(self.arch))
        require_positive("film_thickness_m", self.thickness_m, "film thickness", "m")
        if self.dome_depth_m is not None:
            if self.kind is not FilmKind.DOME:
                raise InvalidDesign("dome_depth_m", f"a dome depth applies to a dome film only, "
                                                    f"not to a {self.kind.value} film")
            require_positive("dome_depth_m", self.dome_depth_m, "dome depth", "m")
        object.__setattr__(self, "segments", require_count("segments", self.segments, "segments",
                                                           MIN_FILM_SEGMENTS, MAX_FILM_SEGMENTS))
        ratio = require_positive("arch_depth_ratio", self.arch_depth_ratio, "arch depth ratio", "")
        object.__setattr__(self, "arch_depth_ratio", ratio)
        if ratio != 1.0 and self.kind is not FilmKind.SEMI_CYLINDER:
            raise InvalidDesign("arch_depth_ratio", f"an arch depth ratio applies to a semi-cylinder film only, "
                                                    f"not to a {self.kind.value} film (got {ratio:g})")
        low, high = ARCH_DEPTH_RATIO_RANGE
        if not low <= ratio <= high:
            raise InvalidDesign("arch_depth_ratio", f"arch depth ratio must be from {low:g} to {high:g} "
                                                    f"(depth over half-width), got {ratio:g}")

    def check_frame(self, frame: FrameDesign) -> None:
        """Cross-field rules between a film and the frame it covers."""
        if self.kind is FilmKind.SEMI_CYLINDER and frame.n_ribs != 2:
            raise InvalidDesign("film", f"a semi-cylinder film needs the two-rib frame, got n = {frame.n_ribs} "
                                "(use dome or flat)")
        smallest = profiles.min_width(frame.polygon())
        if 2 * self.thickness_m >= smallest:
            raise InvalidDesign("film_thickness_m", f"film thickness {self.thickness_m * 1e3:.3g} mm is too thick "
                                f"for an opening {smallest * 1e3:.3g} mm across")
        mouth = smallest - 2 * self.thickness_m
        if self.kind is not FilmKind.FLAT and mouth <= frame.section_diameter_m:
            raise InvalidDesign("rim_m", f"the film's mouth, {mouth * 1e3:.3g} mm across inside a "
                                f"{smallest * 1e3:.3g} mm opening, is no wider than the frame section "
                                f"{frame.section_diameter_m * 1e3:.3g} mm: the ribs would seal the cup shut")
        if self.kind is FilmKind.DOME and self.dome_depth_m is not None and \
                self.dome_depth_m > frame.frame_length_m:
            raise InvalidDesign("dome_depth_m", f"dome depth {self.dome_depth_m * 1e3:.4g} mm is deeper than "
                                f"the frame is long ({frame.frame_length_m * 1e3:.4g} mm)")
        if self.kind is FilmKind.SEMI_CYLINDER:
            half_width = frame.rim_m / 2 if self.arch is Arch.SHORT else frame.rib_m
            if self.arch_depth_ratio * half_width <= 2 * self.thickness_m:
                raise InvalidDesign("arch_depth_ratio", f"an arch {self.arch_depth_ratio * half_width * 1e3:.3g} mm "
                                    f"deep (ratio {self.arch_depth_ratio:g} of its {half_width * 1e3:.3g} mm "
                                    f"half-width) must exceed twice the film thickness {self.thickness_m * 1e3:.3g} mm")
        if self.kind is FilmKind.DOME and self.dome_depth_m is not None and self.dome_depth_m <= 2 * self.thickness_m:
            raise InvalidDesign("dome_depth_m", f"dome depth {self.dome_depth_m * 1e3:.3g} mm must exceed twice "
                                f"the film thickness {self.thickness_m * 1e3:.3g} mm")

    def to_record(self) -> dict:
        record = {"kind": self.kind.value, "arch": self.arch.value if self.kind is FilmKind.SEMI_CYLINDER else None,
                  "thickness_m": self.thickness_m, "dome_depth_m": self.dome_depth_m, "segments": self.segments}
        if self.arch_depth_ratio != 1.0:
            record["arch_depth_ratio"] = self.arch_depth_ratio
        return record


def semi_cylinder_cup(length_m: float, diameter_m: float, thickness_m: float, segments: int,
                      closed_ends: bool = True, depth_scale: float = 1.0) -> Cup:
    """Half cylinder along x, ``length_m`` long, arch ``diameter_m`` across y.

    ``depth_scale`` > 1 makes a deeper (half-elliptic) arch.  Open ends let the
    cavity run out through both end faces.
    """
    r, t = diameter_m / 2, thickness_m
    outer = extrude_along_x(half_disc_yz(r, segments, depth_scale), -length_m / 2, length_m / 2)
    inner_r = r - t
    inner_scale = (depth_scale * r - t) / inner_r
    reach = length_m / 2 - t if closed_ends else length_m / 2 + t
    inner = extrude_along_x(half_disc_yz(inner_r, segments, inner_scale), -reach, reach)
    form = ArchForm(half_length_m=length_m / 2, radius_m=r, depth_m=depth_scale * r, inner_radius_m=inner_r,
                    inner_depth_m=inner_scale * inner_r, inner_half_length_m=reach, facets=segments)
    return Cup(outer=outer, inner=inner, opening=profiles.rectangle(length_m, diameter_m),
               inner_footprint=profiles.rectangle(2 * reach, 2 * inner_r), depth_m=depth_scale * r, form=form)


def dome_cup(polygon, depth_m: float, thickness_m: float, rings: int) -> Cup:
    """Closed dome over a convex polygon (see the module docstring)."""
    poly = profiles.as_polygon(polygon)
    phi = np.linspace(0.0, np.pi / 2, rings + 1)
    scale = np.cos(phi)
    scale[-1] = 0.0
    outer = ring_solid(poly, scale, depth_m * np.sin(phi))
    inner_poly = offset_polygon(poly, -thickness_m)
    inner = ring_solid(inner_poly, scale, (depth_m - thickness_m) * np.sin(phi))
    form = DomeForm(polygon=poly, inner_polygon=inner_poly, depth_m=depth_m, inner_depth_m=depth_m - thickness_m,
                    rings=rings)
    return Cup(outer=outer, inner=inner, opening=poly, inner_footprint=inner_poly, depth_m=depth_m, form=form)


def flat_cup(polygon, thickness_m: float) -> Cup:
    """A flat plate over the polygon, ``thickness_m`` thick, its mid-plane in
    z = 0 (the frame's centre plane, so the film is stretched across the rims)."""
    poly = profiles.as_polygon(polygon)
    return Cup(outer=extrude(poly, -thickness_m / 2, thickness_m / 2), inner=None, opening=poly,
               inner_footprint=None, depth_m=thickness_m / 2,
               form=PlateForm(polygon=poly, z0_m=-thickness_m / 2, z1_m=thickness_m / 2))


def frame_cup(frame: FrameDesign, film: FilmDesign) -> Cup:
    """The cup of ``film`` over ``frame``, in the DI's own frame."""
    film.check_frame(frame)
    if film.kind is FilmKind.SEMI_CYLINDER:
        a, b = frame.rib_m, frame.rim_m
        if film.arch is Arch.SHORT:
            return semi_cylinder_cup(2 * a, b, film.thickness_m, film.segments, depth_scale=film.arch_depth_ratio)
        cup = semi_cylinder_cup(b, 2 * a, film.thickness_m, film.segments, depth_scale=film.arch_depth_ratio)
        turn = rotation_z(np.pi / 2)
        return Cup(outer=placed(cup.outer, turn, np.zeros(3), "long-arch film"),
                   inner=placed(cup.inner, turn, np.zeros(3), "long-arch film"),
                   opening=cup.opening @ turn[:2, :2].T, inner_footprint=cup.inner_footprint @ turn[:2, :2].T,
                   depth_m=cup.depth_m, form=replace(cup.form, turn_rad=np.pi / 2))
    if film.kind is FilmKind.DOME:
        depth = film.dome_depth_m if film.dome_depth_m is not None else math.sqrt(frame.frontal_area_m2 / math.pi)
        return dome_cup(frame.polygon(), depth, film.thickness_m, film.segments // 2)
    return flat_cup(frame.polygon(), film.thickness_m)
