"""Every numeric tolerance of the geometry kernel, in one place.

Values are SI (metres, square metres, radians) unless a name says otherwise.
"""

from dataclasses import dataclass


@dataclass(frozen=True)
class Tolerances:
    #: Two lengths closer than this are the same length (1 nm).
    length_m: float = 1e-9
    #: A constraint is reported active when its slack is below this share of
    #: the quantity it bounds.
    active_rel: float = 1e-6
    #: Strict inequalities ("tips must not touch") are enforced with this margin.
    strict_margin_m: float = 1e-7
    #: Relative agreement expected between a mesh volume and its analytic value
    #: for a well-refined primitive (checks in the tests use their own, looser,
    #: stated tolerances where the facetting error is larger).
    volume_rel: float = 1e-9
    #: A solver's answer within this share of the frame length of a bound (or
    #: of the QP's peak) is snapped onto it: convex solvers stop a few
    #: nanometres short of an active bound.
    solver_rel: float = 1e-6
    #: Smallest triangle area, m^2, below which a facet is degenerate.
    degenerate_area_m2: float = 1e-16
    #: A rotation matrix's determinant may differ from +1 by this, unitless
    #: (the rounding of a product of a few rotations).
    rotation_det: float = 1e-9
    #: A ring scale within this of 1 is the full outline, unitless.
    scale_rel: float = 1e-12
    #: The edges of a simple closed polygon turn 2 pi within this, radians;
    #: a polygon that winds twice or folds back is off by at least pi.
    turning_rad: float = 1e-6


TOL = Tolerances()
