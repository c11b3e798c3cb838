"""``python -m snn_bench``: the ``snn-bench`` command (:mod:`snn_bench.cli`)."""

import sys

from .cli import main

sys.exit(main())
