"""OpenFOAM cases for drag inducers: in a wind tunnel, and spinning on their tail in still air.

:mod:`~cfd_cases.spec` (presets and their ranges), :mod:`~cfd_cases.writer`
(the tunnel case, with its body checks), :mod:`~cfd_cases.case_files` (what
every case folder shares: scripts, field files, numerics, decomposition),
:mod:`~cfd_cases.intersections` (faces that pass through each other),
:mod:`~cfd_cases.records` (the case states and the checked records
``case.json``, ``status.json`` and ``batch.json``), :mod:`~cfd_cases.runner`, :mod:`~cfd_cases.tables` (the
tables of OpenFOAM's function objects), :mod:`~cfd_cases.forces` (the drag
history), :mod:`~cfd_cases.residuals`, :mod:`~cfd_cases.results`,
:mod:`~cfd_cases.stopping` (when C_d has settled), :mod:`~cfd_cases.symmetry`
(mirror planes of a body, for a cut tunnel), :mod:`~cfd_cases.wall` (y+),
:mod:`~cfd_cases.mesh_study`, :mod:`~cfd_cases.gci`, :mod:`~cfd_cases.plots`,
:mod:`~cfd_cases.slurm`; the rotating cases :mod:`~cfd_cases.rotor` (a rotor
in a rotating zone of still air), :mod:`~cfd_cases.couette` (the exact
Taylor-Couette check), :mod:`~cfd_cases.rotor_results` (the torque about the
axis) and :mod:`~cfd_cases.pictures` (velocity slices).
"""
