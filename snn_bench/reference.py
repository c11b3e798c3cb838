"""The old path of :mod:`snn_bench.harness.released` (the module moved there), kept for the
callers that import it from here (``tests/envs``)."""

from .harness.released import REFERENCE_ENV, reference_dir

__all__ = ["REFERENCE_ENV", "reference_dir"]
