"""Non-circular gear pairs for series-elastic legs.

From jump requirements to a ratio profile (``requirements``), the stroke it
gives (``stroke`` for the model, ``simulate`` for its integration), the
transmission function of a pair (``transmission``, ``expression``), its
pitch curves (``pitch``) and their CSV tables (``tables``), teeth cut by a
rack rolled along each curve (``rack``, ``teeth``), tooth and meshing checks
(``toothcheck``, ``meshing``, with the outline geometry under it in
``contact``), gear bodies (``body``), standard spur gears (``spur``), and the
whole pair from its design record to files, its record ``mesh_check.json``
and pictures (``pair``, ``pictures``), a built pair's folder and its record
read back and held to its files (``pair_record``), the parts as STEP
solids and DXF outlines (``cad``, on ``cad_wires``, written by
``cad_files``);
then the teeth's strength (``toothform`` for Lewis' construction on one
tooth, ``strength`` for the pair along its turn), the stroke through a built pair
(``as_cut``) and the design search (``candidates`` for its grid, rows
and ranking rule, ``choose`` for the search).

The public surface is listed in ``__all__``; names are loaded on first use.
"""

from geomtools.lazy import lazy_public

_PUBLIC = {
    "JumpRequirements": "requirements",
    "rotational_profile": "requirements",
    "StrokeModel": "stroke",
    "simulate_stroke": "simulate",
    "simulate_variants": "simulate",
    "LinearGearbox": "stroke",
    "TableGearbox": "stroke",
    "read_cut_pair": "as_cut",
    "simulate_pair": "as_cut",
    "CandidateGrid": "candidates",
    "ChoiceResult": "choose",
    "choose_pair": "choose",
    "write_choice": "choose",
    "pair_strength": "strength",
    "spring_torque": "strength",
    "StrengthReport": "strength",
    "PitchPair": "pitch",
    "RatioProfile": "transmission",
    "linear_ratio": "transmission",
    "table_ratio": "transmission",
    "expression_ratio": "expression",
    "elliptical_pair": "pitch",
    "pitch_pair": "pitch",
    "read_ratio_table": "tables",
    "write_pitch_csv": "tables",
    "RackCutter": "rack",
    "PitchCurve": "teeth",
    "ToothedProfile": "teeth",
    "circle_curve": "teeth",
    "cut_teeth": "teeth",
    "ToothReport": "toothcheck",
    "check_teeth": "toothcheck",
    "MeshingReport": "meshing",
    "MeshingVerdict": "meshing",
    "MeshingRecord": "pair_record",
    "PairRecord": "pair_record",
    "read_pair_record": "pair_record",
    "check_meshing": "meshing",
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
    "GEAR_FORMATS": "cad_files",
    "body_solid": "cad",
    "pair_solids": "cad",
    "pair_assembly": "cad",
    "spur_solid": "cad",
    "rack_solid": "cad",
    "pair_dxf_layers": "cad",
    "spur_dxf_layers": "cad",
    "rack_dxf_layers": "cad",
}

__all__, __getattr__ = lazy_public(__name__, _PUBLIC)
