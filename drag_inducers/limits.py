"""Bounds on the facet and part counts of drag-inducer designs.

Kept apart from the geometry modules so that the command line can state them
in its help without importing the mesh libraries.
"""

#: Most facets round a rod a design may ask for (the build time grows with
#: their square: 128 take about 4 s).
MAX_ROD_SEGMENTS = 128

#: Smallest facet count round a full circle a catalogue shape may ask for.
MIN_SHAPE_SEGMENTS = 16

#: Most facets round a full circle of a catalogue shape.
MAX_SHAPE_SEGMENTS = 512

#: Facets round the rim ring of a catalogue shape's frame (its ``frame.stl``).
RIM_RING_SEGMENTS = 16

#: Most DIs a tail may carry in the torque models.
MAX_DI_COUNT = 16
