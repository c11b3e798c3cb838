"""``snn-bench``: the console script, one command with the harness's verbs.

``snn-bench run [OPTIONS]`` is ``python -m snn_bench.run [OPTIONS]``; ``snn-bench list`` is
``python -m snn_bench.run --list``; ``snn-bench leaderboard render|validate ...`` is ``python
-m snn_bench.leaderboard render|validate ...``.
"""

from __future__ import annotations

import sys
from collections.abc import Sequence

USAGE = """usage: snn-bench {run,list,leaderboard} ...

Train and score spiking and DNN agents on the SnnBench environments.

commands:
  run          train and score a suite or a grid (snn-bench run --help)
  list         print environments, agents, suites, budgets and energy profiles
  leaderboard  render or validate leaderboard files (snn-bench leaderboard --help)
"""


def main(argv: Sequence[str] | None = None) -> int:
    """Dispatch to the verb's own command line; an unknown verb exits 2 with one line."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print(USAGE, end="")
        return 0 if args else 2
    verb, rest = args[0], args[1:]
    if verb == "run":
        from .run import main as run_main

        return run_main(rest, prog="snn-bench run")
    if verb == "list":
        from .run import main as run_main

        return run_main(["--list", *rest], prog="snn-bench list")
    if verb == "leaderboard":
        from .leaderboard import main as leaderboard_main

        return leaderboard_main(rest, prog="snn-bench leaderboard")
    print(f"snn-bench: error: unknown command {verb!r} (run, list, leaderboard)", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
