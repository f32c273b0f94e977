"""Cups: the outer and inner solids a film shell, its mould and its CFD body are cut from.

Every film of aerotail, on a T frame or in the exploratory catalogue, is a
thin shell whose opening lies in the plane z = 0 of the DI's own frame and
which bulges towards +z, the flow direction: the air arrives from -z and
enters the open side.  A :class:`Cup` holds two closed solids standing on
z = 0:

- ``outer``: bounded by the film's outer surface;
- ``inner``: bounded by its inner surface (the mould's form), standing on the
  inner footprint ``inner_footprint``.

The film is ``outer - inner - plug``, where the plug is the inner footprint
extruded through the opening plane, so the shell is open at z = 0 and closed
everywhere else.  A film with open ends (an open-ended semi-cylinder) has an
``inner`` that runs out through the ends of ``outer``.

Each cup also says what it is exactly (``Cup.form``: an :class:`ArchForm`,
:class:`DomeForm`, :class:`PlateForm` or :class:`HullForm`), the figures
its solids were facetted from, so that a CAD solid of the same film can be
built with true surfaces (:mod:`drag_inducers.cad`) without reading them
back from the meshes.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from manifold3d import Manifold

from geomtools import profiles
from geomtools.solids import difference, extrude, offset_polygon, union

#: Height of the base plate a mould stands on, and how far it reaches beyond
#: the form, metres.
MOULD_BASE_THICKNESS_M = 0.003
MOULD_BASE_MARGIN_M = 0.005


@dataclass(frozen=True)
class ArchForm:
    """A half cylinder, or half-elliptic arch, with its axis along x
    (:func:`drag_inducers.films.semi_cylinder_cup`), then turned about z.

    Attributes
    ----------
    half_length_m : float
        Half the outer length along the axis.
    radius_m, depth_m : float
        The outer arch's half-width (along y) and depth (along z).
    inner_radius_m, inner_depth_m : float
        The cavity's.
    inner_half_length_m : float
        Half the cavity's length: shorter than the outer for closed ends,
        longer for open ones (the cavity runs out through them).
    facets : int
        Facets of the meshes' arches over their half turn.
    turn_rad : float
        Turn about +z from the axis along x.
    """

    half_length_m: float
    radius_m: float
    depth_m: float
    inner_radius_m: float
    inner_depth_m: float
    inner_half_length_m: float
    facets: int
    turn_rad: float = 0.0


@dataclass(frozen=True)
class DomeForm:
    """A dome over a star-shaped polygon (:func:`drag_inducers.films.dome_cup`):
    the polygon scaled by cos(phi) lifted to ``depth_m`` sin(phi).

    Attributes
    ----------
    polygon, inner_polygon : (m, 2) float, metres
        The outer and the cavity's outline at z = 0.
    depth_m, inner_depth_m : float
    rings : int
        Rings of the meshes from rim to crest (phi in equal steps).
    """

    polygon: np.ndarray
    inner_polygon: np.ndarray
    depth_m: float
    inner_depth_m: float
    rings: int


@dataclass(frozen=True)
class PlateForm:
    """A flat plate over a polygon from ``z0_m`` to ``z1_m`` (:func:`drag_inducers.films.flat_cup`)."""

    polygon: np.ndarray
    z0_m: float
    z1_m: float


@dataclass(frozen=True)
class HullForm:
    """A polyhedral cup (:func:`drag_inducers.convex_cups.convex_cup`): the
    convex hulls of ``points`` (outer) and ``inner_points`` (the cavity),
    (k, 3) metres each."""

    points: np.ndarray
    inner_points: np.ndarray


@dataclass(frozen=True)
class Cup:
    """The solids of one film; see the module docstring.

    Attributes
    ----------
    outer, inner : Manifold
        In metres, DI frame, standing on z = 0 (``inner`` may be ``None`` for a
        flat film, which is a plate with no cavity).
    opening : (m, 2) float
        Outline of the film in the z = 0 plane (its frontal polygon), metres.
    inner_footprint : (k, 2) float
        Outline of ``inner`` in the z = 0 plane, metres.
    depth_m : float
        Depth of the outer surface along +z.
    form : ArchForm, DomeForm, PlateForm or HullForm
        What the solids are exactly (module docstring).
    """

    outer: Manifold
    inner: Manifold | None
    opening: np.ndarray
    inner_footprint: np.ndarray | None
    depth_m: float
    form: ArchForm | DomeForm | PlateForm | HullForm | None = field(default=None, compare=False, repr=False)

    @property
    def frontal_area_m2(self) -> float:
        return profiles.area(self.opening)


def film_solid(cup: Cup) -> Manifold:
    """The film shell: ``outer`` minus the cavity and the opening plug."""
    if cup.inner is None:
        return cup.outer
    plug = extrude(cup.inner_footprint, -cup.depth_m, 0.0)
    return difference(cup.outer, [cup.inner, plug], "film shell (outer minus cavity)")


def mould_solid(cup: Cup) -> Manifold:
    """The positive form the film is heat-shrunk on, standing on a base plate.

    The form is the cup's inner solid; a flat film gets its own outline raised
    on the plate as a cutting template.
    """
    form = cup.inner if cup.inner is not None else cup.outer
    footprint = cup.inner_footprint if cup.inner is not None else cup.opening
    base_outline = offset_polygon(footprint, MOULD_BASE_MARGIN_M)
    base = extrude(base_outline, -MOULD_BASE_THICKNESS_M, 0.0)
    return union([base, form], "mould (form on its base)")


def half_disc_yz(radius_m: float, segments: int, depth_scale: float = 1.0) -> np.ndarray:
    """Half disc (or half ellipse) in the (y, z) plane, z >= 0, counter-clockwise.

    ``depth_scale`` stretches z: 1 gives a semicircle of depth ``radius_m``.
    """
    t = np.linspace(0.0, np.pi, segments + 1)
    return np.column_stack([radius_m * np.cos(t), depth_scale * radius_m * np.sin(t)])
