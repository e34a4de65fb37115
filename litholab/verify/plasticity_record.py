"""The record of the verification group ``plasticity``, shared by the group's case modules.

:mod:`litholab.verify.plasticity` lists the group's cases and
:mod:`litholab.verify.plasticity_benchmarks` holds two of them; both build
their records here, so that the case list imports its cases and no case
imports the list.
"""

from __future__ import annotations

from .report import Record

GROUP = "plasticity"
"""Name of the verification group."""


def plasticity_record(case, method, resolution, metric, value, reference, error, wall, order=None,
                      **extra) -> Record:
    """A :class:`~litholab.verify.report.Record` of the group ``plasticity``.

    Parameters
    ----------
    case, method, metric : str
        The record's case, method and metric names.
    resolution : sequence of int
        Cells in x and y.
    value, reference, error : float or None
        The case's computed value, its reference value and the error between them (None where a case has none).
    wall : float
        Wall time of the run (s).
    order : float, optional
        Convergence order; ``nan`` marks an error at round-off (no convergence order).
    **extra
        Further entries of the record's ``extra`` mapping.
    """
    return Record(case=case, group=GROUP, method=method, resolution=list(resolution), metric=metric,
                  value=None if value is None else float(value),
                  reference=None if reference is None else float(reference),
                  error=None if error is None else float(error), wall_s=float(wall), order=order, extra=extra)
