"""Pages from leaderboard files: ``leaderboard.md`` and one self-contained ``index.html``,
written by ``python -m snn_bench.leaderboard render`` (and the README's results section).

Per suite the page opens with a short summary (each spiking agent beside its DNN twin: reward,
success, walked, energy per inference and the ratio, with the budget:
:func:`snn_bench.boards.tables.summary_rows`), then the plots (:mod:`snn_bench.boards.plots`),
then the full tables, collapsed, sortable by any column with a few lines of inline script. The
page fetches nothing: plots are inline SVG, the script and the style are in the page.

Trace files
    An entry's optional ``trace`` names the JSON file a cell wrote (``trace.json``; relative to
    its leaderboard file's folder, or absolute) with any of: ``com``: ``height_m`` and
    ``vertical_velocity_m_s``, the torso's height and vertical velocity per step of one
    evaluation episode of the hexapod; ``pca``: ``raw`` (the observations), ``encoded`` (the
    trained encoder's spike counts) and optionally ``untrained`` (the same observations through
    the untrained encoder), each with ``components`` (the first two principal components per
    step) and optionally ``explained_variance_ratio``. A missing, unreadable or malformed trace
    is named in the plot's note and skipped.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from pathlib import Path

from ..storage import write_text
from .board import Board, load_boards
from .board_file import LeaderboardError
from .plots import DrawnPlot, plots
from .tables import (
    MEASURED_HEADER,
    PUBLISHED_HEADER,
    SUMMARY_HEADER,
    html_table,
    markdown_table,
    measured_rows,
    published_rows,
    references,
    summary_rows,
)

MARKDOWN_NAME = "leaderboard.md"

HTML_NAME = "index.html"

WALKED_NOTE = (
    "walked: in measured rows, the share of evaluation episodes that walked by the harness's "
    "rule (`snn_bench.envs.hexapod.walked`); in the papers' rows, yes or X (did not walk). "
    "CoT is the physical cost of transport; paper CoT the seed paper's own formula "
    "(`snn_bench.envs.cot.paper_cost_of_transport`, Hexapod-v0 only), the one its Table 2 "
    "reports. Hexapod-v0 is the authors' robot (dm_control's quadruped with six legs); "
    "HexapodTorque-v0 the paper's prose version, on which the rows before 2026-12-20 ran."
)
"""What the tables' ``walked`` column holds, said in the introduction of both pages."""


def render(paths: Sequence[str | Path], out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``leaderboard.md`` and ``index.html`` for the leaderboard files ``paths`` into
    ``out_dir`` (created if missing); return their paths.

    Raises:
        LeaderboardError: a file is missing, not JSON or schema-invalid.
    """
    boards = load_boards(paths)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    markdown_path, html_path = out / MARKDOWN_NAME, out / HTML_NAME
    write_text(markdown_path, markdown(boards))
    write_text(html_path, html_page(boards, [plots(b) for b in boards]))
    return markdown_path, html_path


README_BEGIN = "<!-- results:begin (written by python -m snn_bench.leaderboard render --readme) -->"

README_END = "<!-- results:end -->"


def update_readme(readme: str | Path, paths: Sequence[str | Path]) -> Path:
    """Replace the text between :data:`README_BEGIN` and :data:`README_END` in ``readme`` with
    the Markdown tables of the leaderboard files ``paths`` (suites as ``###`` headings), so the
    README's results are the render command's, never typed.

    Raises:
        LeaderboardError: a leaderboard file is missing or invalid, or ``readme`` lacks the
            two markers (in this order).
    """
    readme = Path(readme)
    text = readme.read_text()
    begin, end = text.find(README_BEGIN), text.find(README_END)
    if begin < 0 or end < begin:
        raise LeaderboardError(
            f"{readme}: needs the lines {README_BEGIN!r} and {README_END!r} (in this order)"
        )
    boards = load_boards(paths)
    # without the page's title and its note on index.html (the README has its own)
    body = markdown(boards, level=2).split("\n", 3)[3].strip()
    new = text[: begin + len(README_BEGIN)] + "\n" + body + "\n" + text[end:]
    write_text(readme, new)
    return readme


def markdown(boards: Sequence[Board], level: int = 1) -> str:
    """The Markdown page: per leaderboard file, its measured and its published rows; its title
    is a heading of ``level`` (``#`` for 1), the suites one level below, their parts two."""
    h1, h2, h3 = ("#" * (level + i) for i in range(3))
    lines = [f"{h1} snn-bench leaderboards", ""]
    lines.append(
        f"Plots: `{HTML_NAME}` beside this file. Published rows are the papers' "
        "numbers (other simulators and budgets), not measurements of this package. " + WALKED_NOTE
    )
    for board in boards:
        data = board.data
        lines += ["", f"{h2} Suite `{data['suite']}` ({board.path.name})", ""]
        lines.append(
            f"Written {data['generated_at']}; budget of the last merge: `{data['budget']}`."
        )
        measured, published = board.rows("measured"), board.rows("published")
        summary = summary_rows(measured)
        if summary:
            lines += ["", f"{h3} Summary: each SNN beside its DNN twin", ""]
            lines += markdown_table(SUMMARY_HEADER, summary)
        lines += ["", f"{h3} Measured", ""]
        lines += (
            markdown_table(MEASURED_HEADER, measured_rows(measured))
            if measured
            else ["No measured rows."]
        )
        if published:
            refs = references(published)
            lines += ["", f"{h3} Published (from the papers)", ""]
            lines += markdown_table(PUBLISHED_HEADER, published_rows(published, refs))
            lines += [""] + [f"[{n}] {citation}" for citation, n in refs.items()]
    return "\n".join(lines) + "\n"


_STYLE = """
body { font-family: sans-serif; margin: 1.5em 2em; color: #222; }
h1 { margin: 0 0 0.2em; } h2 { margin: 0.8em 0 0.2em; } h3 { margin: 0.6em 0 0.3em; }
p.lead { margin: 0.2em 0 0.5em; }
table { border-collapse: collapse; font-size: 0.85em; margin-bottom: 1em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
th { background: #eee; }
table.sortable th { cursor: pointer; }
details > summary { cursor: pointer; font-weight: bold; margin: 0.6em 0; }
figure.plot { margin: 1.5em 0; }
figure.plot svg { max-width: 100%; height: auto; }
p.note { color: #a33; }
"""

SORT_SCRIPT = """
document.querySelectorAll("table.sortable th").forEach((th, column) => {
  th.addEventListener("click", () => {
    const body = th.closest("table").tBodies[0];
    const down = th.dataset.order !== "up";
    th.dataset.order = down ? "up" : "down";
    const key = (row) => {
      const text = row.cells[column].textContent.trim();
      const number = parseFloat(text.replace(/,/g, ""));
      return Number.isNaN(number) ? [1, text] : [0, number];
    };
    const rows = [...body.rows].sort((a, b) => {
      const [x, y] = [key(a), key(b)];
      const order = x[0] - y[0] || (x[1] < y[1] ? -1 : x[1] > y[1] ? 1 : 0);
      return down ? order : -order;
    });
    rows.forEach((row) => body.appendChild(row));
  });
});
"""
"""Sorts a ``table.sortable`` by the column whose header is clicked (numbers by value, numbers
before text; a second click reverses)."""


def html_page(boards: Sequence[Board], figures: Sequence[Sequence[DrawnPlot]]) -> str:
    """The self-contained HTML page: per leaderboard file, its summary, ``figures`` and its
    tables (module docstring)."""
    links = " · ".join(f'<a href="#{b.anchor}">{html.escape(b.data["suite"])}</a>' for b in boards)
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>snn-bench leaderboards</title>",
        f"<style>{_STYLE}</style></head><body>",
        "<h1>snn-bench leaderboards</h1>",
        f'<p class="lead">Suites: {links}. Per suite: a summary, the plots, then every row '
        "(click a header to sort).</p>",
    ]
    for board, plots_of_board in zip(boards, figures, strict=True):
        parts.append(_html_section(board, plots_of_board))
    parts.append(f"<script>{SORT_SCRIPT}</script></body></html>")
    return "\n".join(parts) + "\n"


def _html_section(board: Board, figures: Sequence[DrawnPlot]) -> str:
    data = board.data
    measured, published = board.rows("measured"), board.rows("published")
    summary = summary_rows(measured)
    parts = [
        f'<section id="{board.anchor}"><h2>Suite <code>{html.escape(data["suite"])}</code> '
        f"({html.escape(board.path.name)})</h2>",
        "<h3>Summary: each SNN beside its DNN twin</h3>",
        html_table(SUMMARY_HEADER, summary, sortable=True)
        if summary
        else "<p>No spiking row with a DNN twin.</p>",
        "<h3>Plots</h3>",
        *(_html_figure(p) for p in figures),
        f"<details><summary>Measured rows ({len(measured)})</summary>",
        f"<p>Written {html.escape(data['generated_at'])}; budget of the last merge: "
        f"<code>{html.escape(data['budget'])}</code>. {html.escape(WALKED_NOTE)}</p>",
        html_table(MEASURED_HEADER, measured_rows(measured), sortable=True)
        if measured
        else "<p>No measured rows.</p>",
        "</details>",
    ]
    if published:
        refs = references(published)
        parts += [
            f"<details><summary>Published (from the papers; {len(published)} rows)</summary>",
            "<p>The papers' numbers (other simulators and budgets), kept apart from the "
            "measured rows and drawn as such.</p>",
            html_table(PUBLISHED_HEADER, published_rows(published, refs), sortable=True),
            "<ol>" + "".join(f"<li>{html.escape(c)}</li>" for c in refs) + "</ol>",
            "</details>",
        ]
    parts.append("</section>")
    return "\n".join(parts)


def _html_figure(plot: DrawnPlot) -> str:
    title = f"<figcaption>{html.escape(plot.title)}</figcaption>"
    note = f'<p class="note">{html.escape(plot.note)}</p>' if plot.note else ""
    if plot.svg is None:
        return f'<figure class="plot skipped" id="{plot.id}">{title}{note}</figure>'
    return f'<figure class="plot" id="{plot.id}">{title}{plot.svg}{note}</figure>'
