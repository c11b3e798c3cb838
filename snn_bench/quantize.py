"""The old path of :mod:`snn_bench.scoring.quantize` (the module moved there), kept for the
callers that import it from here (``tests/agents``, ``tests/benchmarks``)."""

from .scoring.quantize import evaluate_quantized

__all__ = [
    "evaluate_quantized",
]
