"""Drag inducers: frame budget and optimisation, DI geometry, tail, torque models.

The public surface is listed in ``__all__``; names are loaded on first use, so
that importing one light module (the budget) does not pay for cvxpy or the
mesh kernel.
"""

from geomtools.lazy import lazy_public

_PUBLIC = {
    "max_frame_length_m": "budget",
    "required_speed_m_per_s": "budget",
    "FrameDesign": "frame",
    "FrameLimits": "optimise",
    "FrameCandidate": "optimise",
    "FrameOptimisation": "optimise",
    "optimise_frames": "optimise",
    "FilmDesign": "films",
    "FilmKind": "films",
    "Arch": "films",
    "ConnectionStyle": "layout",
    "placed_polygon": "layout",
    "width_profile": "layout",
    "TailDesign": "parts",
    "DIDesign": "build",
    "build_di_set": "build",
    "write_di_set": "build",
    "ShapeDesign": "build",
    "build_shape_set": "build",
    "write_shape_set": "build",
    "DI_SET_FORMATS": "build",
    "SHAPE_SET_FORMATS": "build",
    "CadPart": "cad",
    "di_parts": "cad",
    "di_solids": "cad",
    "shape_parts": "cad",
    "shape_solids": "cad",
    "frame_outline_loops": "cad",
    "SHAPES": "catalogue",
    "shape_cup": "catalogue",
    "TorqueResult": "ranking.torque",
    "tail_torques": "ranking.torque",
    "polygon_torques": "ranking.torque",
    "effective_cd": "ranking.torque",
    "max_balance_angle_deg": "ranking.torque",
    "OperatingPoint": "ranking.rows",
    "RankRow": "ranking.rows",
    "TailTorque": "ranking.rows",
    "Ranking": "ranking.rank",
    "rank_designs": "ranking.rank",
    "compare_rankings": "ranking.agreement",
    "style_comparison": "ranking.style_pairs",
    "write_ranking_csv": "ranking.output",
    "plot_ranking": "ranking.output",
}

__all__, __getattr__ = lazy_public(__name__, _PUBLIC)
