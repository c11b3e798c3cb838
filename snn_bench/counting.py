"""The old path of :mod:`snn_bench.scoring.counting` (the module moved there), kept for the
callers that import it from here (``tests/agents``, ``tests/benchmarks``)."""

from .scoring.counting import OpCounter

__all__ = [
    "OpCounter",
]
