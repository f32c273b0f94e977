"""The ranges every input of the gear tools is held to, in one place (SI units).

The gear tools design the transmissions of small printed robots: gears up to
about a metre across, modules from the finest a resin printer resolves to
some tens of millimetres, jumps of insect-sized to large robots.  Inside
these ranges every step (cutting, checking, meshing, simulating) works and
finishes in bounded time; outside them a value is refused with the range it
left, before any work is done.  The modules that check a value re-export
its bound (:data:`gears.pair.MAX_TEETH`, ...); the command line states each
in its options' help.

This module holds numbers only, so that the command line can quote them
without importing the geometry.
"""

from __future__ import annotations

import math

__all__ = [
    "ACTUATOR_MASS_RANGE_KG",
    "BODY_MASS_RANGE_KG",
    "BORE_SIZE_RANGE_M",
    "CENTRE_DISTANCE_RANGE_M",
    "JUMP_HEIGHT_RANGE_M",
    "MAX_BODY_LENGTH_M",
    "MAX_BORE_CLEARANCE_M",
    "MAX_EXPRESSION_CHARS",
    "MAX_RACK_LENGTH_M",
    "MAX_RACK_TEETH",
    "MAX_SPUR_DIAMETER_M",
    "MAX_SPUR_TEETH",
    "MAX_STROKE_STEPS",
    "MAX_TABLE_BYTES",
    "MAX_TEETH",
    "MAX_TURN_RAD",
    "MIN_HUB_WALL_M",
    "MIN_STROKE_STEPS",
    "MIN_SPUR_TEETH",
    "MIN_TEETH",
    "MIN_THICKNESS_M",
    "MODULE_RANGE_M",
    "PAIR_RESOLUTION_RANGES",
    "RATIO_RANGE",
    "STROKE_RANGE_M",
]

# -- jump requirements and the stroke -----------------------------------------

#: Body masses, kg: 10 mg to 100 kg.
BODY_MASS_RANGE_KG = (1e-5, 100.0)
#: Actuator moving masses, kg: as the body's.
ACTUATOR_MASS_RANGE_KG = BODY_MASS_RANGE_KG
#: Apex heights of the jump, m: 1 mm to 100 m.
JUMP_HEIGHT_RANGE_M = (1e-3, 100.0)
#: Spring strokes, m: 0.1 mm to 10 m.
STROKE_RANGE_M = (1e-4, 10.0)
#: Most steps of the sampling step a simulated stroke may take; the
#: simulated time is at most this many steps (and 10 s).
MAX_STROKE_STEPS = 20_000
#: Fewest steps of the sampling step in a stroke's time scale ``2 sqrt(M / k)``.
MIN_STROKE_STEPS = 10

# -- transmission functions ---------------------------------------------------

#: Transmission ratios anywhere along a stroke or a turn: the pitch point may
#: divide the line of centres no more unevenly than 1 : 100 (the published
#: pair ends at 0.04).
RATIO_RANGE = (0.01, 100.0)
#: Longest driving turn of a pair, rad: beyond one turn the driving pitch
#: curve would overlap itself.
MAX_TURN_RAD = 2.0 * math.pi
#: Largest ratio table file, bytes (some 200,000 rows).
MAX_TABLE_BYTES = 10_000_000
#: Longest expression text of a transmission function, characters.
MAX_EXPRESSION_CHARS = 2000

# -- teeth --------------------------------------------------------------------

#: Centre distances of a pair, m: 1 mm to 1 m.
CENTRE_DISTANCE_RANGE_M = (1e-3, 1.0)
#: Modules, m: 0.1 mm to 50 mm.  The rack cutter itself is pure geometry and
#: takes any module; the spur gear and the pair are held to this range.
MODULE_RANGE_M = (0.1e-3, 50e-3)
#: Pitches along the driving curve of a pair.  Either gear may carry at most
#: :data:`MAX_TEETH`: a closed pair's driven gear carries the pitches times
#: the driving turns it takes to close.  The meshing check's work grows with
#: about the square of the count (a 63-tooth elliptical pair took 6.6 times
#: as long as a 21-tooth one).
MIN_TEETH = 6
MAX_TEETH = 100
#: Teeth of a spur gear (cutting and checking grow with the count: about
#: 0.44 s for 20 teeth, six times that for 120).
MIN_SPUR_TEETH = 6
MAX_SPUR_TEETH = 300
#: Largest tip diameter of a spur gear, m.
MAX_SPUR_DIAMETER_M = 1.0
#: Most teeth of a mating rack, and its longest length (teeth times pitch), m.
MAX_RACK_TEETH = 300
MAX_RACK_LENGTH_M = 1.0

#: How finely a pair is sampled and cut, each a whole number in its range:
#: pitch-curve samples over the turn, rack placements per pitch when the
#: teeth are cut, poses of the meshing check per pitch.  ``gears build`` has no
#: option for them and cuts at the top of each range (the defaults of
#: :class:`gears.pair.GearPairDesign`); the bottom is the coarsest that still
#: cuts and checks a tooth, for quick runs.  The work of cutting and checking
#: grows with each (the meshing check with the poses, the union of the cuts with
#: the placements), so a pair's record read back (``mesh_check.json``'s
#: ``design``) is held to the same ranges before anything is rebuilt from it.
PAIR_RESOLUTION_RANGES = {
    "samples": (8, 2000),
    "placements_per_pitch": (8, 32),
    "mesh_samples_per_pitch": (8, 16),
}

# -- bodies -------------------------------------------------------------------

#: Longest length of a body (face width, hub wall, hub boss), m.
MAX_BODY_LENGTH_M = 1.0
#: Thinnest face width, m.
MIN_THICKNESS_M = 0.1e-3
#: Bore sizes (across flats or diameter), m.  Up to 100 mm the 96-sided hub
#: disk stays within 0.03 mm of its circle, well inside the thinnest hub wall.
BORE_SIZE_RANGE_M = (0.1e-3, 0.1)
#: Thinnest hub wall, m: a thinner one leaves the bore's corners all but on
#: the hub's rim, and the body's mesh breaks there.
MIN_HUB_WALL_M = 0.2e-3
#: Largest print clearance of a bore, each side, m.
MAX_BORE_CLEARANCE_M = 1e-3
