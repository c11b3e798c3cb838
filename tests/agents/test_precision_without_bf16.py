"""The precision tests pass on a CPU without bfloat16 units, emulated here on any CPU.

The test suite runs on machines with AMX (Intel Xeon), with AVX512-BF16 and with AVX2 only (AMD
EPYC). A test that assumes bfloat16 units fails only on the last kind, so this one runs
``tests/agents/test_precision.py`` in a fresh interpreter with ``SNN_BENCH_NO_BF16=1``
(:data:`snn_bench.agents.precision.NO_BF16_ENV`), where :func:`bf16_supported` answers False:
every test must pass or skip through its ``needs_bf16`` guard.
"""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

from snn_bench.agents import precision as precision_mod

PRECISION_TESTS = Path(__file__).with_name("test_precision.py")


def test_precision_tests_pass_without_bf16_units() -> None:
    env = {**os.environ, precision_mod.NO_BF16_ENV: "1"}
    result = subprocess.run(
        [
            sys.executable,
            "-m",
            "pytest",
            "-q",
            "-p",
            "no:cacheprovider",
            "--benchmark-disable",
            "-rs",
            str(PRECISION_TESTS),
        ],
        env=env,
        capture_output=True,
        text=True,
        timeout=500,
        check=False,
    )
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]
    assert "no bfloat16 matrix units" in result.stdout  # the needs_bf16 guards took effect
    assert " failed" not in result.stdout
