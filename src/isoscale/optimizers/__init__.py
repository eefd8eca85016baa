"""Optimisers over gridded design spaces: Culling (paper, section II) and exhaustive search."""

from .culling import Culling, cull
from .exhaustive import exhaustive_search
from .result import OptimizeResult

__all__ = ["Culling", "OptimizeResult", "cull", "exhaustive_search"]
