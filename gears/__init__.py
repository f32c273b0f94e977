"""Non-circular gear pairs for series-elastic legs.

From jump requirements to a ratio profile (``requirements``), the stroke it
gives (``simulate``), the pitch curves of a pair for any transmission
function (``pitch``), teeth cut by a rack rolled along each curve
(``rack``, ``teeth``), tooth and mesh checks (``toothcheck``, ``meshing``),
gear bodies (``body``), standard spur gears (``spur``), and the whole pair
from its design record to files and pictures (``pair``, ``pictures``).

The public surface is listed in ``__all__``; names are loaded on first use.
"""

from geomtools.lazy import lazy_public

_PUBLIC = {
    "JumpRequirements": "requirements",
    "rotational_profile": "requirements",
    "StrokeModel": "simulate",
    "simulate_stroke": "simulate",
    "simulate_variants": "simulate",
    "PitchPair": "pitch",
    "RatioProfile": "pitch",
    "linear_ratio": "pitch",
    "table_ratio": "pitch",
    "expression_ratio": "pitch",
    "elliptical_pair": "pitch",
    "pitch_pair": "pitch",
    "read_ratio_table": "pitch",
    "write_pitch_csv": "pitch",
    "RackCutter": "rack",
    "PitchCurve": "teeth",
    "ToothedProfile": "teeth",
    "circle_curve": "teeth",
    "cut_teeth": "teeth",
    "ToothReport": "toothcheck",
    "check_teeth": "toothcheck",
    "MeshReport": "meshing",
    "check_mesh": "meshing",
    "Bore": "body",
    "BoreKind": "body",
    "BodySpec": "body",
    "gear_body": "body",
    "SpurGear": "spur",
    "spur_gear": "spur",
    "involute_thickness": "spur",
    "FRAME_CONVENTION": "pair",
    "GearPair": "pair",
    "GearPairDesign": "pair",
    "build_pair": "pair",
    "write_pair": "pair",
}

__all__, __getattr__ = lazy_public(__name__, _PUBLIC)
