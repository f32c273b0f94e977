"""Printable gear bodies: a toothed outline extruded, with hub, bore and chamfers.

The body's outline (teeth and hub disk, in the gear's frame, metres) is
extruded along +z from 0 to the face width.  A hub boss of the hub disk's
radius stands ``hub_length_m`` proud of the top face.  The bore runs through
both: a hexagon (across flats ``size``, for the nut the prototypes glue in,
two flats parallel to the x axis) or a circle, each opened by the print
clearance.  The outline is first simplified to :data:`BODY_SIMPLIFY_M`.
Every outer edge of the toothed slab is chamfered by
``chamfer_m`` as a stair of ``chamfer_steps`` inward offsets of the outline,
each step lower than a print layer, so the stair prints as the chamfer.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from manifold3d import CrossSection, JoinType, Manifold, OpType

from gears.limits import (
    BORE_SIZE_RANGE_M,
    MAX_BODY_LENGTH_M,
    MAX_BORE_CLEARANCE_M,
    MIN_HUB_WALL_M,
    MIN_THICKNESS_M,
)
from geomtools.errors import InvalidDesign
from geomtools.solids import checked, stepped_prism, without_slivers
from geomtools.validate import require_positive

__all__ = ["BODY_SIMPLIFY_M", "BORE_SIZE_RANGE_M", "CIRCLE_SEGMENTS", "MAX_BODY_LENGTH_M",
           "MAX_BORE_CLEARANCE_M", "MIN_HUB_WALL_M", "MIN_THICKNESS_M", "BodySpec", "Bore", "BoreKind",
           "SlabLayer", "gear_body", "slab_layers"]

#: Outline vertices closer than this to the line through their neighbours are
#: dropped before a body is made, m.
BODY_SIMPLIFY_M = 1e-6
#: The bore's prism reaches this far past both faces of the body, m, so the
#: cut leaves no skin of rounding over the hole.
BORE_OVERSHOOT_M = 1e-3
#: Sides of the polygons that stand for the hub disk, the boss and a round
#: bore (manifold3d's circles, a vertex at angle 0).
CIRCLE_SEGMENTS = 96


def _shown(length_m: float) -> str:
    """A length for a message: millimetres under a metre, metres above."""
    return f"{length_m * 1e3:.6g} mm" if abs(length_m) < 1.0 else f"{length_m:.6g} m"


def _length_within(field: str, value: float, low: float, high: float, what: str) -> None:
    """InvalidDesign on ``field`` unless ``low <= value <= high`` (lengths in m)."""
    if not low <= value <= high:
        raise InvalidDesign(field, f"{what} {_shown(value)} is outside the range {_shown(low)} "
                                   f"to {_shown(high)}")


class BoreKind(enum.StrEnum):
    """Shapes of the shaft hole."""

    HEX = "hex"
    ROUND = "round"


@dataclass(frozen=True)
class Bore:
    """The shaft hole.

    Parameters
    ----------
    kind : BoreKind
    size_m : float, m
        Across flats of the hexagon, or the diameter of the round bore.
    clearance_m : float, m
        Added to each side (print clearance), 0 to :data:`MAX_BORE_CLEARANCE_M`.

    Raises
    ------
    InvalidDesign
        On ``bore`` for an unknown kind or a size outside
        :data:`BORE_SIZE_RANGE_M`, on ``bore_clearance_m`` for a clearance
        out of range.
    """

    kind: BoreKind
    size_m: float
    clearance_m: float = 0.1e-3

    def __post_init__(self) -> None:
        if not isinstance(self.kind, BoreKind):
            raise InvalidDesign("bore", f"bore kind must be hex or round, got {self.kind!r}")
        require_positive("bore", self.size_m, "bore size", "m")
        _length_within("bore", self.size_m, *BORE_SIZE_RANGE_M, "bore size")
        if not (isinstance(self.clearance_m, (int, float)) and math.isfinite(self.clearance_m)
                and self.clearance_m >= 0.0):
            raise InvalidDesign("bore_clearance_m", f"bore clearance must be a finite number "
                                                    f">= 0, got {self.clearance_m!r}")
        _length_within("bore_clearance_m", self.clearance_m, 0.0, MAX_BORE_CLEARANCE_M,
                       "bore clearance")

    @classmethod
    def parse(cls, text: str, parse_length, clearance_m: float = 0.1e-3) -> Bore:
        """``hex:5.5mm`` or ``round:3mm`` (``parse_length`` turns the size into metres)."""
        kind, sep, size = str(text).partition(":")
        try:
            bore_kind = BoreKind(kind.strip().lower())
        except ValueError:
            raise InvalidDesign("bore", f"bore {text!r} must be hex:SIZE or round:SIZE, e.g. "
                                        f"hex:5.5mm") from None
        if not sep or not size.strip():
            raise InvalidDesign("bore", f"bore {text!r} needs a size after the colon, e.g. "
                                        f"{bore_kind.value}:5.5mm")
        return cls(bore_kind, parse_length(size.strip()), clearance_m)

    @property
    def circumradius_m(self) -> float:
        """Radius of the circle through the bore's corners (with clearance), m."""
        inradius = self.size_m / 2.0 + self.clearance_m
        return inradius / math.cos(math.pi / 6.0) if self.kind is BoreKind.HEX else inradius

    def section(self) -> CrossSection:
        inradius = self.size_m / 2.0 + self.clearance_m
        if self.kind is BoreKind.ROUND:
            return CrossSection.circle(inradius, CIRCLE_SEGMENTS)
        corners = [(self.circumradius_m * math.cos(math.pi / 3.0 * k),
                    self.circumradius_m * math.sin(math.pi / 3.0 * k)) for k in range(6)]
        return CrossSection([corners])

    def describe(self) -> str:
        return f"{self.kind.value}:{self.size_m * 1e3:g}mm"


@dataclass(frozen=True)
class BodySpec:
    """Third dimension of a gear body (SI units).

    Parameters
    ----------
    thickness_m : float
        Face width of the toothed slab, :data:`MIN_THICKNESS_M` to
        :data:`MAX_BODY_LENGTH_M`.
    bore : Bore or None
        None: a solid body without hole or hub boss.
    hub_wall_m : float
        Material between the bore's corners and the hub's rim,
        :data:`MIN_HUB_WALL_M` to :data:`MAX_BODY_LENGTH_M`.
    hub_length_m : float
        Boss above the top face, 0 (no boss) to :data:`MAX_BODY_LENGTH_M`.
    chamfer_m : float
        Edge chamfer, >= 0, under a third of the thickness.
    chamfer_steps : int
        Offsets making each chamfer, >= 1.

    Raises
    ------
    InvalidDesign
        For a value out of its range (the field is named, the value quoted).
    """

    thickness_m: float
    bore: Bore | None
    hub_wall_m: float = 2e-3
    hub_length_m: float = 2e-3
    chamfer_m: float = 0.3e-3
    chamfer_steps: int = 3

    def __post_init__(self) -> None:
        require_positive("thickness_m", self.thickness_m, "gear thickness", "m")
        require_positive("hub_wall_m", self.hub_wall_m, "hub wall", "m")
        _length_within("thickness_m", self.thickness_m, MIN_THICKNESS_M, MAX_BODY_LENGTH_M,
                       "gear thickness")
        _length_within("hub_wall_m", self.hub_wall_m, MIN_HUB_WALL_M, MAX_BODY_LENGTH_M, "hub wall")
        if self.bore is not None and not isinstance(self.bore, Bore):
            raise InvalidDesign("bore", f"bore must be a Bore or None, got {self.bore!r}")
        for name, what in (("hub_length_m", "hub length"), ("chamfer_m", "chamfer")):
            value = getattr(self, name)
            if isinstance(value, bool) or not isinstance(value, (int, float)) \
                    or not math.isfinite(value) or value < 0.0:
                raise InvalidDesign(name, f"{what} must be a finite number >= 0, got {value!r}")
        _length_within("hub_length_m", self.hub_length_m, 0.0, MAX_BODY_LENGTH_M, "hub length")
        if self.chamfer_m >= self.thickness_m / 3.0:
            raise InvalidDesign("chamfer_m", f"chamfer {self.chamfer_m * 1e3:g} mm must be under a "
                                             f"third of the thickness {self.thickness_m * 1e3:g} mm")
        if isinstance(self.chamfer_steps, bool) or not isinstance(self.chamfer_steps, int) \
                or self.chamfer_steps < 1:
            raise InvalidDesign("chamfer_steps", f"chamfer_steps must be a whole number >= 1, got "
                                                 f"{self.chamfer_steps!r}")

    @property
    def hub_radius_m(self) -> float:
        """Radius of the hub disk and boss (0 without a bore), m."""
        if self.bore is None:
            return 0.0
        return self.bore.circumradius_m + self.hub_wall_m


@dataclass(frozen=True)
class SlabLayer:
    """One prism of a body's toothed slab.

    Attributes
    ----------
    section : manifold3d.CrossSection
        Metres: the simplified outline or one of its inward offsets.
    z0_m, z1_m : float, m
        The prism runs from ``z0_m`` up to ``z1_m`` (``z1_m = t - z0_m``).
    """

    section: CrossSection
    z0_m: float
    z1_m: float


def slab_layers(outline: CrossSection, spec: BodySpec, what: str = "gear body") -> list[SlabLayer]:
    """The prisms whose union is the toothed slab of :func:`gear_body`.

    The outline is simplified to :data:`BODY_SIMPLIFY_M`; with a chamfer of
    ``n`` steps, offset ``i`` of it (inset ``c (n - i) / n``, mitred) runs
    from ``c i / n`` to ``t - c i / n`` for ``i = 0 .. n - 1``, and the
    outline itself from ``c`` to ``t - c``: the union is the stair that
    prints as the chamfer.  Without a chamfer, the outline from 0 to ``t``.
    The B-rep solids (:mod:`gears.cad`) are built from the same layers.

    Returns
    -------
    list of SlabLayer
        The most inset first, the outline last.

    Raises
    ------
    InvalidDesign
        On ``chamfer_m`` when an offset consumes the outline.
    """
    t = spec.thickness_m
    c = spec.chamfer_m
    # Facets of the generated flanks meet at tiny angles; merging vertices
    # within a micrometre (far under any printer's resolution) keeps the
    # mesh small.
    outline = outline.simplify(BODY_SIMPLIFY_M)
    if c <= 0.0:
        return [SlabLayer(outline, 0.0, t)]
    n = spec.chamfer_steps
    layers = []
    for i in range(n):
        inset = c * (n - i) / n
        section = outline.offset(-inset, JoinType.Miter, 2.0)
        if section.is_empty():
            raise InvalidDesign("chamfer_m", f"a chamfer of {c * 1e3:g} mm consumes the outline "
                                             f"of the {what}")
        z = c * i / n
        layers.append(SlabLayer(section, z, t - z))
    layers.append(SlabLayer(outline, c, t - c))
    return layers


def gear_body(outline: CrossSection, spec: BodySpec, what: str = "gear body") -> Manifold:
    """The 3D body of a gear whose 2D outline (hub disk included) is ``outline``.

    Returns
    -------
    manifold3d.Manifold
        Metres, the gear axis on z, bottom face at z = 0.
    """
    t = spec.thickness_m
    slab = slab_layers(outline, spec, what)
    layers = []
    if len(slab) > 1:
        # The union of the layers is a stair: built as one mesh when each
        # offset lies inside the next, else by the union.
        sections = [layer.section for layer in slab]
        steps = [layer.z0_m for layer in slab]
        stair = stepped_prism([*sections, *sections[-2::-1]],
                              [*steps, *[t - z for z in steps[::-1]]], f"{what} slab")
        if stair is not None:
            layers.append(stair)
        else:
            for i, layer in enumerate(slab[:-1]):
                z = layer.z0_m
                prism = checked(Manifold.extrude(layer.section, t - 2.0 * z), f"{what} chamfer layer")
                layers.append(prism.translate((0.0, 0.0, z)))
            core = checked(Manifold.extrude(slab[-1].section, t - 2.0 * slab[-1].z0_m), f"{what} slab")
            layers.append(core.translate((0.0, 0.0, slab[-1].z0_m)))
    else:
        layers.append(checked(Manifold.extrude(slab[0].section, t), f"{what} slab"))
    if spec.hub_length_m > 0.0 and spec.bore is not None:
        boss = Manifold.extrude(CrossSection.circle(spec.hub_radius_m, CIRCLE_SEGMENTS),
                                spec.hub_length_m + t / 2.0)
        layers.append(checked(boss, f"{what} hub").translate((0.0, 0.0, t / 2.0)))
    body = checked(Manifold.batch_boolean(layers, OpType.Add), f"{what} union")
    if spec.bore is not None:
        height = t + spec.hub_length_m
        bore = checked(Manifold.extrude(spec.bore.section(), height + 2.0 * BORE_OVERSHOOT_M),
                       f"{what} bore")
        body = checked(body - bore.translate((0.0, 0.0, -BORE_OVERSHOOT_M)), f"{what} bore cut")
    return without_slivers(body, what)
