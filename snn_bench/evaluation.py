"""The old path of :mod:`snn_bench.scoring.evaluation` (the module moved there), kept for the
callers that import it from here (``tests/agents``, ``tests/benchmarks``)."""

from .scoring.evaluation import evaluate

__all__ = [
    "evaluate",
]
