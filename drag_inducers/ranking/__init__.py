"""The ranking of drag inducers: torque models, rank rows, agreement with a
reference, style pairs, and the ranking's files.

Modules: ``torque`` (the torque models of spec section 6), ``batch_torques``
(every model's torque of many designs at once), ``rows`` (a design as the
ranking reads it, the operating point, the metrics), ``separation`` (which
torque intervals overlap), ``agreement`` (Spearman's rho and the pairs the
uncertainties cannot separate), ``style_pairs`` (style 1 against style 2 of
one frame), ``rank`` (:func:`rank_designs`), ``inputs`` (results and
measured-torque CSV files, rows merged by design) and ``output``
(``ranking.csv``, ``ranking.json`` and the chart).  Case folders are read
into rows by :mod:`cfd_cases.rank_cases`, which this package does not import.
"""

from geomtools.lazy import lazy_public

_PUBLIC = {
    "MEASURED_KEY": "torque",
    "TorqueModel": "torque",
    "TorqueResult": "torque",
    "tail_torques": "torque",
    "polygon_torques": "torque",
    "effective_cd": "torque",
    "max_balance_angle_deg": "torque",
    "DesignTorques": "batch_torques",
    "batch_torques": "batch_torques",
    "OperatingPoint": "rows",
    "RankRow": "rows",
    "TailTorque": "rows",
    "METRICS": "rows",
    "DEFAULT_METRIC": "rows",
    "CFD_METRIC": "rows",
    "RankComparison": "agreement",
    "compare_rankings": "agreement",
    "spearman_rho": "agreement",
    "style_comparison": "style_pairs",
    "TAIL_CD_RANGE": "rank",
    "Ranking": "rank",
    "rank_designs": "rank",
    "TailCase": "inputs",
    "merge_rows": "inputs",
    "read_measured_csv": "inputs",
    "read_results_csv": "inputs",
    "rig_frames": "inputs",
    "plot_ranking": "output",
    "write_ranking_csv": "output",
}

__all__, __getattr__ = lazy_public(__name__, _PUBLIC)
