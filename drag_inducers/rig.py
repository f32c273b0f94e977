"""The published rig: its limits, operating point, designs and measured torques.

These are facts of the published study (spec, drag_inducers sections 3 and 7),
kept apart from the code that uses them so that a study, its file reader, the
ranking and the tests read one copy:

- :data:`PUBLISHED_LIMITS`, the frame limits of the rig's optimisation;
- :data:`RIG_OMEGA_RAD_PER_S` and :data:`RIG_TAIL_RADIUS_M`, the operating point;
- :data:`RIG_TORQUE_NM`, the measured torque of each of the ten designs;
- :data:`RIG_FAMILIES` and :func:`rig_designs`, the designs a.1 .. e.2;
- :data:`CATALOGUE_CD` and :data:`CATALOGUE_SHAPE`, the published uniform-flow
  C_d of each film's shape, used where a design has no CFD of its own.
"""

from __future__ import annotations

from dataclasses import dataclass

from drag_inducers.build import DIDesign
from drag_inducers.films import Arch, FilmDesign, FilmKind
from drag_inducers.layout import ConnectionStyle
from drag_inducers.optimise import FrameLimits, FrameOptimisation

__all__ = [
    "CATALOGUE_CD",
    "CATALOGUE_SHAPE",
    "PUBLISHED_LIMITS",
    "RIG_FAMILIES",
    "RIG_OMEGA_RAD_PER_S",
    "RIG_TAIL_RADIUS_M",
    "RIG_TORQUE_NM",
    "RigDesign",
    "RigEntry",
    "rig_designs",
    "rig_entries",
]

#: The rig's limits (spec, drag_inducers section 3).
PUBLISHED_LIMITS = FrameLimits(frame_length_m=0.12, max_width_m=0.05, max_reach_m=0.05,
                               min_rim_m=0.002, max_ribs=8)

#: Rig operating point and measured torques of the two DIs, N m (section 7).
RIG_OMEGA_RAD_PER_S = 150.0
RIG_TAIL_RADIUS_M = 0.05
RIG_TORQUE_NM = {
    "a.1": 24.98e-3, "a.2": 29.82e-3, "b.1": 20.56e-3, "b.2": 23.02e-3, "c.1": 14.78e-3,
    "c.2": 15.46e-3, "d.1": 17.25e-3, "d.2": 17.93e-3, "e.1": 11.72e-3, "e.2": 12.49e-3,
}

#: Design letter -> (rib count, film, arch) of the rig designs; each letter
#: is built in both connection styles (``a.1``, ``a.2``).
RIG_FAMILIES = {
    "a": (2, FilmKind.SEMI_CYLINDER, Arch.SHORT),
    "b": (2, FilmKind.SEMI_CYLINDER, Arch.LONG),
    "c": (3, FilmKind.DOME, Arch.SHORT),
    "d": (4, FilmKind.DOME, Arch.SHORT),
    "e": (5, FilmKind.DOME, Arch.SHORT),
}

#: C_d of a design with no CFD result and none supplied: the published
#: uniform-flow CFD of the film's shape (section 7): the hemispherical cup for
#: a dome, the plate for a flat film, the middle of the semi-cylinders' 1.37
#: to 1.40.
CATALOGUE_CD = {FilmKind.DOME: 1.43, FilmKind.FLAT: 1.23, FilmKind.SEMI_CYLINDER: 1.385}

#: Catalogue shape each film's C_d comes from, for the label.
CATALOGUE_SHAPE = {FilmKind.DOME: "hemisphere cup", FilmKind.FLAT: "flat plate",
                   FilmKind.SEMI_CYLINDER: "semi-cylinders"}


@dataclass(frozen=True)
class RigEntry:
    """What names one rig design: its rib count, film and connection style."""

    name: str
    n_ribs: int
    film: FilmDesign
    style: ConnectionStyle


def rig_entries() -> list[RigEntry]:
    """The ten rig designs a.1 .. e.2 as rib count, film and style, in order."""
    return [RigEntry(f"{letter}.{int(style)}", n_ribs, FilmDesign(film, arch), style)
            for letter, (n_ribs, film, arch) in RIG_FAMILIES.items()
            for style in (ConnectionStyle.BETWEEN_RIBS, ConnectionStyle.ALONG_RIB)]


@dataclass(frozen=True)
class RigDesign:
    """One rig design by its published name (``"c.2"``)."""

    name: str
    design: DIDesign


def rig_designs(optimisation: FrameOptimisation, **design_options) -> list[RigDesign]:
    """The ten rig designs from the optimal frame of each rib count.

    ``design_options`` go to every :class:`DIDesign` (``material=``).

    Raises
    ------
    ValueError
        When the optimisation has no feasible frame of a rib count a design needs.
    """
    frames = {c.n_ribs: c for c in optimisation.candidates if c.feasible}
    designs = []
    for entry in rig_entries():
        if entry.n_ribs not in frames:
            raise ValueError(f"design {entry.name} needs a feasible frame with n = {entry.n_ribs}")
        designs.append(RigDesign(entry.name, DIDesign(frame=frames[entry.n_ribs].design(), film=entry.film,
                                                      style=entry.style, **design_options)))
    return designs
