"""The stages of a study, one module each, run in order by :func:`aerotail.study.run_study`.

:mod:`~aerotail.stages.common` (the inputs every stage is given, the form of
its result, progress and stage stamps), :mod:`~aerotail.stages.frames`,
:mod:`~aerotail.stages.designs`, :mod:`~aerotail.stages.cfd`,
:mod:`~aerotail.stages.ranking`, :mod:`~aerotail.stages.gears` and
:mod:`~aerotail.stages.prints`.  Each stage is a function of the study's
:class:`~aerotail.stages.common.StageInputs` and the results of the stages it
needs, and returns a frozen result with ``to_record``, ``from_record`` and
``warnings``; the statuses are enums of each stage's own concern.  Each writes
its records last, stamped with a content hash of its inputs, so that a re-run
redoes only what is missing or stale.
"""
