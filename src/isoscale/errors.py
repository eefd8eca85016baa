"""The exception of input that cannot be used: what the command line reports as bad input (exit 2)."""

from __future__ import annotations

__all__ = ["InputError"]


class InputError(ValueError):
    """Input found unusable while it is checked, before any work: a study file, a checkpoint, an option.

    :class:`~isoscale.studies.StudyError` and :class:`~isoscale.optimizers.checkpoint.CheckpointError`
    derive from it. Any other exception during a run, a :class:`ValueError` included, is a bug.
    """
