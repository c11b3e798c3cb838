"""The arm-reach family (``SnnBench/ArmReach*``): its envs report success (a reach within the
goal tolerance), so its rows are drawn in the success-rate plot."""

from __future__ import annotations

from .base import Family

FAMILY = Family("reach", prefixes=("SnnBench/ArmReach",), reports_success=True)
