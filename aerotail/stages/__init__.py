"""The stages of a study, one module each, chained by :func:`aerotail.study.run_study`.

:mod:`~aerotail.stages.common` (progress and stage stamps),
:mod:`~aerotail.stages.designs`, :mod:`~aerotail.stages.cfd`,
:mod:`~aerotail.stages.ranking`, :mod:`~aerotail.stages.gears` and
:mod:`~aerotail.stages.prints`.  Each stage returns the section of the study's
summary it owns; each writes its records last, stamped with a content hash of
its inputs, so that a re-run redoes only what is missing or stale.
"""
