"""Design searches: Optuna over a design space, with CFD in the loop.

:mod:`design_search.optimiser` is the search itself (storage, resume,
workers); :mod:`design_search.di_space` and :mod:`design_search.di_search`
search a drag inducer's design for the most torque on the spinning tail.
The package sits above ``drag_inducers`` and ``cfd_cases``; neither imports it.
"""
