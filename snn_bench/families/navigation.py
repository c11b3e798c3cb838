"""The mapless-navigation family (``SnnBench/MaplessNav-*``): success, and worlds of pairs.

The test world has 200 fixed start-goal pairs, the authors' own evaluation: an evaluation with
``eval_pairs`` plays pair ``i`` in its ``i``-th episode (reset option ``pair``).
"""

from __future__ import annotations

from .base import Family


class Navigation(Family):
    """The navigation rules (module docstring)."""

    def episode_options(self, index: int) -> dict:
        """Episode ``index`` plays the world's fixed pair ``index``."""
        return {"pair": index}


FAMILY = Navigation("navigation", prefixes=("SnnBench/MaplessNav-",), reports_success=True)
