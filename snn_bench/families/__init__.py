"""Env families as plug-ins: what the harness and the page know of one kind of env.

A family (:class:`~snn_bench.families.base.Family`) names its env ids (exact ids or prefixes)
and gives the harness what is particular to them: the extra info values an evaluation sums per
episode, reset options for worlds with fixed start-goal pairs, the extra scores, what the
analysis trace records per step, whether the envs report success, and the page's plots of that
family. Every module of this package but :mod:`~snn_bench.families.base` is a family and
defines ``FAMILY``; they are found by :func:`families`, so adding an env family is one new file.
An env id no family claims gets :data:`~snn_bench.families.base.GENERIC` (no extras).
"""

from __future__ import annotations

import importlib
import pkgutil
from functools import cache

from .base import GENERIC, Family

__all__ = ["GENERIC", "Family", "families", "family_of"]


@cache
def families() -> tuple[Family, ...]:
    """Every family of this package, by module name."""
    found = []
    for module in sorted(pkgutil.iter_modules(__path__), key=lambda m: m.name):
        if module.name != "base":
            found.append(importlib.import_module(f"{__name__}.{module.name}").FAMILY)
    return tuple(found)


def family_of(env_id: str) -> Family:
    """The family that claims ``env_id``: by exact id, else by the longest matching prefix,
    else :data:`GENERIC`."""
    for family in families():
        if env_id in family.env_ids:
            return family
    prefixed = [(len(p), f) for f in families() for p in f.prefixes if env_id.startswith(p)]
    return max(prefixed, key=lambda pair: pair[0])[1] if prefixed else GENERIC
