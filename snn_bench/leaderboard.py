"""``python -m snn_bench.leaderboard``: render or check leaderboard files.

``render [FILES...] [--out DIR] [--readme PATH]`` writes ``leaderboard.md`` and a
self-contained ``index.html`` (:mod:`snn_bench.boards.page`); ``validate FILES...`` checks
files (:mod:`snn_bench.boards.board_file`). Bad input exits with status 2 and one line naming
it. Importing this module loads neither torch nor matplotlib.
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Sequence
from pathlib import Path

from .boards.board_file import DEFAULT_DIR, LeaderboardError, load


def _render_command(args: argparse.Namespace) -> int:
    from .boards.page import render

    files = [Path(f) for f in args.files] or sorted(DEFAULT_DIR.glob("*.json"))
    if not files:
        raise LeaderboardError(f"{DEFAULT_DIR}/: no leaderboard files (*.json) to render")
    out = Path(args.out) if args.out else files[0].parent
    markdown, page = render(files, out)
    print(f"wrote {markdown} and {page}")
    if args.readme:
        from .boards.page import update_readme

        print(f"updated the results section of {update_readme(args.readme, files)}")
    return 0


def _validate_command(args: argparse.Namespace) -> int:
    for file in args.files:
        data = load(file)
        print(f"{file}: valid ({len(data['entries'])} entries, suite {data['suite']!r})")
    return 0


def build_parser(prog: str = "python -m snn_bench.leaderboard") -> argparse.ArgumentParser:
    """The ``python -m snn_bench.leaderboard`` argument parser."""
    parser = argparse.ArgumentParser(
        prog=prog,
        description="Render or check snn-bench leaderboard files.",
    )
    commands = parser.add_subparsers(dest="command", required=True)
    render = commands.add_parser(
        "render", help="write leaderboard.md and a self-contained index.html with the plots"
    )
    render.add_argument(
        "files", nargs="*", help=f"leaderboard JSON files (default: {DEFAULT_DIR}/*.json)"
    )
    render.add_argument("--out", help="output folder (default: the first file's folder)")
    render.add_argument(
        "--readme",
        metavar="PATH",
        help="also write the tables between the results markers of PATH (e.g. README.md)",
    )
    render.set_defaults(run=_render_command)
    check = commands.add_parser("validate", help="check leaderboard files against the schema")
    check.add_argument("files", nargs="+", help="leaderboard JSON files")
    check.set_defaults(run=_validate_command)
    return parser


def main(argv: Sequence[str] | None = None, prog: str = "python -m snn_bench.leaderboard") -> int:
    """Run the command line; bad input prints one line naming it and returns 2."""
    args = build_parser(prog).parse_args(argv)
    try:
        return args.run(args)
    except LeaderboardError as error:
        print(f"snn_bench.leaderboard: {error}", file=sys.stderr)
        return 2
    except OSError as error:
        where = f"{error.filename}: " if error.filename else ""
        print(f"snn_bench.leaderboard: {where}{error.strerror or error}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
