"""Pages from leaderboard files: ``leaderboard.md`` (tables per suite) and one self-contained
``index.html`` (the same tables and the plots listed below), written by
``python -m snn_bench.leaderboard render``.

The HTML page has no script and fetches nothing: every plot is an inline SVG drawn with
matplotlib (a bare :class:`matplotlib.figure.Figure`, no pyplot and no GUI backend; text as
paths, dense scatters rasterised into the SVG as PNG data). Measured rows and the papers'
published rows sit in separate tables and are drawn apart (published: hollow or hatched marks,
dashed lines, or their own panel). A plot whose data is absent is not drawn: the page says
why in its place.

Plots, per leaderboard file
    - learning curves: evaluation reward (mean +- std across seeds) against steps, one panel per
      env (id and kwargs), from ``metrics.learning_curve``;
    - reward against energy per inference (log scale), SNN and DNN points, one panel per env;
      spiking agents at the ``loihi`` profile, DNN agents at ``cpu`` (else the first profile
      the entry has); published energies without a reward are drawn as vertical dashed lines;
    - cost of transport against ``env_kwargs.alpha`` and reward without survival against alpha
      (hexapod entries), measured beside the paper's Tables 1-2 (x at zero: did not walk);
    - success rates on the navigation and reach envs (bars; published hatched);
    - centre-of-mass phase portraits (torso height against its vertical velocity) and a PCA of
      the observations, of the encoder's spikes before training and after, from the cells'
      trace files.

Trace files
    An entry's optional ``trace`` names the JSON file ``snn_bench.train`` writes per cell
    (``trace.json``; relative to its leaderboard file's folder, or absolute) with any of:
    ``com``: ``height_m`` and ``vertical_velocity_m_s``, the torso's height and vertical
    velocity per step of one evaluation episode of the hexapod; ``pca``: ``raw`` (the
    observations), ``encoded`` (the trained encoder's spike counts) and optionally
    ``untrained`` (the same observations through the untrained encoder), each with
    ``components`` (the first two principal components per step) and optionally
    ``explained_variance_ratio``. A missing, unreadable or malformed trace is named in the
    plot's note and skipped.
"""

from __future__ import annotations

import html
import io
import json
import math
import re
from collections import defaultdict
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import matplotlib
import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import EngFormatter, NullFormatter

from . import leaderboard

HEXAPOD_ENV_ID = "SnnBench/Hexapod-v0"
SUCCESS_ENV_PREFIXES = ("SnnBench/MaplessNav-", "SnnBench/ArmReach")
"""Env ids whose success rates are plotted (navigation and reach)."""
SNN_PROFILE = "loihi"
DNN_PROFILE = "cpu"
MARKDOWN_NAME = "leaderboard.md"
HTML_NAME = "index.html"
MAX_PANELS = 12
MAX_PCA_CELLS = 4
MAX_POINTS = 1000
"""Trace series longer than this are subsampled evenly for drawing."""
PHASE_ALPHA = 0.6
"""The alpha of the paper's phase portraits (Naya et al. 2021, Figs. 5-7): drawn first."""

WALKED_NOTE = (
    "walked: in measured rows, the share of evaluation episodes that walked by the harness's "
    "rule (`snn_bench.envs.hexapod.walked`); in the papers' rows, yes or X (did not walk). "
    "CoT is the physical cost of transport; paper CoT the seed paper's own formula "
    "(`snn_bench.envs.cot.paper_cost_of_transport`, Hexapod-v0 only), the one its Table 2 "
    "reports. Hexapod-v0 is the authors' robot (dm_control's quadruped with six legs); "
    "HexapodTorque-v0 the paper's prose version, on which the rows before 2026-12-20 ran."
)
"""What the tables' ``walked`` column holds, said in the introduction of both pages."""

_SNN_COLOR = "tab:orange"
_DNN_COLOR = "tab:blue"
_NAMESPACE = "SnnBench/"


@dataclass(frozen=True)
class Board:
    """One leaderboard file and its validated content."""

    path: Path
    data: dict
    _trace_cache: dict[str, dict | str] = field(default_factory=dict, compare=False, repr=False)

    def trace(self, name: str) -> dict | str:
        """The parsed trace file ``name`` (relative to this file's folder, or absolute), or why
        it cannot be read; each file is read once."""
        if name not in self._trace_cache:
            path = Path(name) if Path(name).is_absolute() else self.path.parent / name
            try:
                parsed = json.loads(path.read_text(encoding="utf-8"))
                self._trace_cache[name] = (
                    parsed if isinstance(parsed, dict) else "not a JSON object"
                )
            except (OSError, ValueError) as error:
                self._trace_cache[name] = str(error)
        return self._trace_cache[name]

    @property
    def anchor(self) -> str:
        """An HTML id prefix from the file name."""
        return re.sub(r"[^A-Za-z0-9_-]", "-", self.path.stem)

    def rows(self, source: str) -> list[dict]:
        """The entries of one source, by env id, env kwargs (numbers by value), agent, budget."""
        return sorted(
            (e for e in self.data["entries"] if e["source"] == source), key=_display_order
        )


def _display_order(entry: Mapping) -> tuple:
    kwargs = tuple(
        (k, (0, float(v), "") if isinstance(v, int | float) else (1, 0.0, json.dumps(v)))
        for k, v in sorted(entry["env_kwargs"].items())
    )
    return entry["env_id"], kwargs, _agent_label(entry), entry["budget"]


@dataclass(frozen=True)
class Plot:
    """One figure of the page: its SVG, or the reason it was not drawn."""

    id: str
    title: str
    svg: str | None
    note: str | None = None


def render(paths: Sequence[str | Path], out_dir: str | Path) -> tuple[Path, Path]:
    """Write ``leaderboard.md`` and ``index.html`` for the leaderboard files ``paths`` into
    ``out_dir`` (created if missing); return their paths.

    Raises:
        LeaderboardError: a file is missing, not JSON or schema-invalid.
    """
    boards = [Board(Path(p), leaderboard.load(p)) for p in paths]
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    markdown_path, html_path = out / MARKDOWN_NAME, out / HTML_NAME
    leaderboard.write_atomic(markdown_path, markdown(boards))
    leaderboard.write_atomic(html_path, html_page(boards, [plots(b) for b in boards]))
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
        raise leaderboard.LeaderboardError(
            f"{readme}: needs the lines {README_BEGIN!r} and {README_END!r} (in this order)"
        )
    boards = [Board(Path(p), leaderboard.load(p)) for p in paths]
    # without the page's title and its note on index.html (the README has its own)
    body = markdown(boards, level=2).split("\n", 3)[3].strip()
    new = text[: begin + len(README_BEGIN)] + "\n" + body + "\n" + text[end:]
    leaderboard.write_atomic(readme, new)
    return readme


# Tables ------------------------------------------------------------------------------------

_MEASURED_HEADER = (
    "env",
    "agent",
    "SNN",
    "budget",
    "steps",
    "seeds",
    "reward",
    "success",
    "CoT",
    "paper CoT",
    "walked",
    "reward w/o survival",
    "8-bit reward",
    "energy / inference",
    "run",
)
_PUBLISHED_HEADER = (
    "env",
    "agent",
    "SNN",
    "budget",
    "steps",
    "reward w/o survival",
    "success",
    "distance",
    "CoT",
    "paper CoT",
    "walked",
    "energy / inference",
    "source",
)


def _cell_columns(e: Mapping) -> list[str]:
    """The columns both tables start with: env, agent, SNN, budget, steps."""
    return [
        _env_label(e),
        _agent_label(e),
        "yes" if e["spiking"] else "no",
        e["budget"],
        _count(e["steps"]),
    ]


def _measured_table(entries: Sequence[dict]) -> list[list[str]]:
    return [
        [
            *_cell_columns(e),
            " ".join(str(s) for s in e["seeds"]),
            _aggregate(e["metrics"]["reward"]),
            _aggregate(e["metrics"]["success_rate"]),
            _aggregate(e["metrics"]["cot"]),
            _aggregate(e["metrics"].get("paper_cot")),
            _aggregate(e["metrics"]["walked_rate"]),
            _aggregate(e["metrics"]["reward_without_survival"]),
            _aggregate(e["metrics"]["quantized_reward"]),
            _energy_text(e, preferred_only=True),
            e["run"] or "",
        ]
        for e in entries
    ]


def _published_table(entries: Sequence[dict], refs: Mapping[str, int]) -> list[list[str]]:
    return [
        [
            *_cell_columns(e),
            _aggregate(e["metrics"]["reward_without_survival"]),
            _aggregate(e["metrics"]["success_rate"]),
            _aggregate(e["metrics"]["distance_to_goal"]),
            _aggregate(e["metrics"]["cot"]),
            _aggregate(e["metrics"].get("paper_cot")),
            _walked(e["metrics"]["walked_rate"]),
            _energy_text(e, preferred_only=False),
            f"[{refs[e['citation']]}] {e['paper_table']}",
        ]
        for e in entries
    ]


def _references(entries: Iterable[dict]) -> dict[str, int]:
    refs: dict[str, int] = {}
    for e in entries:
        refs.setdefault(e["citation"], len(refs) + 1)
    return refs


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
        lines += ["", f"{h3} Measured", ""]
        lines += (
            _markdown_table(_MEASURED_HEADER, _measured_table(measured))
            if measured
            else ["No measured rows."]
        )
        if published:
            refs = _references(published)
            lines += ["", f"{h3} Published (from the papers)", ""]
            lines += _markdown_table(_PUBLISHED_HEADER, _published_table(published, refs))
            lines += [""] + [f"[{n}] {citation}" for citation, n in refs.items()]
    return "\n".join(lines) + "\n"


def _markdown_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> list[str]:
    def line(cells: Sequence[str]) -> str:
        return "| " + " | ".join(c.replace("|", "\\|") for c in cells) + " |"

    return [line(header), line(["---"] * len(header)), *(line(r) for r in rows)]


def _html_table(header: Sequence[str], rows: Sequence[Sequence[str]]) -> str:
    head = "".join(f"<th>{html.escape(h)}</th>" for h in header)
    body = "".join(
        "<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>" for row in rows
    )
    return f"<table><thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


_STYLE = """
body { font-family: sans-serif; margin: 2em; color: #222; }
table { border-collapse: collapse; font-size: 0.85em; margin-bottom: 1em; }
th, td { border: 1px solid #bbb; padding: 0.2em 0.5em; text-align: left; vertical-align: top; }
th { background: #eee; }
figure.plot { margin: 1.5em 0; }
figure.plot svg { max-width: 100%; height: auto; }
p.note { color: #a33; }
"""


def html_page(boards: Sequence[Board], figures: Sequence[Sequence[Plot]]) -> str:
    """The self-contained HTML page: per leaderboard file, its tables and ``figures``."""
    parts = [
        "<!DOCTYPE html>",
        '<html lang="en"><head><meta charset="utf-8">',
        "<title>snn-bench leaderboards</title>",
        f"<style>{_STYLE}</style></head><body>",
        "<h1>snn-bench leaderboards</h1>",
        "<p>Published rows are the papers' numbers (other simulators and budgets), kept apart "
        f"from the measured rows and drawn as such. {html.escape(WALKED_NOTE)}</p>",
    ]
    for board, plots_of_board in zip(boards, figures, strict=True):
        data = board.data
        parts.append(
            f'<section id="{board.anchor}"><h2>Suite <code>{html.escape(data["suite"])}</code> '
            f"({html.escape(board.path.name)})</h2>"
            f"<p>Written {html.escape(data['generated_at'])}; budget of the last merge: "
            f"<code>{html.escape(data['budget'])}</code>.</p>"
        )
        measured, published = board.rows("measured"), board.rows("published")
        parts.append("<h3>Measured</h3>")
        parts.append(
            _html_table(_MEASURED_HEADER, _measured_table(measured))
            if measured
            else "<p>No measured rows.</p>"
        )
        if published:
            refs = _references(published)
            parts.append("<h3>Published (from the papers)</h3>")
            parts.append(_html_table(_PUBLISHED_HEADER, _published_table(published, refs)))
            parts.append("<ol>" + "".join(f"<li>{html.escape(c)}</li>" for c in refs) + "</ol>")
        parts.append("<h3>Plots</h3>")
        parts.extend(_html_figure(p) for p in plots_of_board)
        parts.append("</section>")
    parts.append("</body></html>")
    return "\n".join(parts) + "\n"


def _html_figure(plot: Plot) -> str:
    title = f"<figcaption>{html.escape(plot.title)}</figcaption>"
    note = f'<p class="note">{html.escape(plot.note)}</p>' if plot.note else ""
    if plot.svg is None:
        return f'<figure class="plot skipped" id="{plot.id}">{title}{note}</figure>'
    return f'<figure class="plot" id="{plot.id}">{title}{plot.svg}{note}</figure>'


# Formatting --------------------------------------------------------------------------------


def _number(value: float) -> str:
    return f"{value:.4g}"


def _count(value: int | None) -> str:
    return "" if value is None else f"{value:,}"


def _aggregate(metric: Mapping | None) -> str:
    if metric is None:
        return ""
    text = _number(metric["mean"])
    return text if metric["std"] is None else f"{text} ± {_number(metric['std'])}"


def _walked(metric: Mapping | None) -> str:
    if metric is None:
        return ""
    return "yes" if metric["mean"] >= 1.0 else ("X" if metric["mean"] == 0.0 else "partly")


def _joules(value: float) -> str:
    for scale, unit in ((1.0, "J"), (1e-3, "mJ"), (1e-6, "uJ"), (1e-9, "nJ")):
        if value >= scale:
            return f"{value / scale:.3g} {unit}"
    return f"{value / 1e-12:.3g} pJ"


def _energy_text(entry: Mapping, *, preferred_only: bool) -> str:
    if preferred_only:
        point = _energy_point(entry)
        return "" if point is None else f"{point[0]} {_joules(point[1])}"
    return ", ".join(f"{name} {_joules(j)}" for name, j in entry["energy"].items())


def _compact(kwargs: Mapping) -> str:
    return json.dumps(kwargs, sort_keys=True, separators=(",", ":")) if kwargs else ""


def _env_label(entry: Mapping) -> str:
    name = entry["env_id"].removeprefix(_NAMESPACE)
    kwargs = _compact(entry["env_kwargs"])
    return f"{name} {kwargs}" if kwargs else name


def _agent_label(entry: Mapping) -> str:
    overrides = _compact(entry["agent_overrides"])
    return f"{entry['agent']} {overrides}" if overrides else entry["agent"]


def _leaves(kwargs: Mapping) -> list[str]:
    items = []
    for key, value in sorted(kwargs.items()):
        if isinstance(value, Mapping):
            items += _leaves(value)
        else:
            items.append(f"{key}={json.dumps(value)}".replace('"', ""))
    return items


def _series_label(entry: Mapping) -> str:
    """A short label for plots: agent, its overrides' leaf values, and the budget (published:
    ``paper`` and the steps)."""
    label = " ".join([entry["agent"], *_leaves(entry["agent_overrides"])])
    if entry["source"] == "published":
        steps = entry["steps"]
        return f"paper: {label}" + ("" if steps is None else f" ({steps // 1000}k steps)")
    return f"{label} ({entry['budget']})"


def _panel_title(entry: Mapping) -> str:
    return " ".join([entry["env_id"].removeprefix(_NAMESPACE), *_leaves(entry["env_kwargs"])])


def _energy_point(entry: Mapping) -> tuple[str, float] | None:
    """The entry's energy per inference to plot: on ``loihi`` for a spiking agent, on ``cpu``
    for a DNN, else on its first profile by name; None without a positive energy."""
    energy = {name: joules for name, joules in entry["energy"].items() if joules > 0}
    preferred = SNN_PROFILE if entry["spiking"] else DNN_PROFILE
    if preferred in energy:
        return preferred, float(energy[preferred])
    if energy:
        name = sorted(energy)[0]
        return name, float(energy[name])
    return None


# Figures -----------------------------------------------------------------------------------


def plots(board: Board) -> list[Plot]:
    """Every plot of one leaderboard file, drawn or with the reason it is not."""
    makers: list[tuple[str, str, Callable[[Board], tuple[Figure | None, str | None]]]] = [
        (
            "learning-curves",
            "Learning curves (evaluation reward, mean ± std across seeds)",
            _learning_curves,
        ),
        ("reward-vs-energy", "Reward against energy per inference (SNN vs DNN)", _reward_vs_energy),
        (
            "cot-vs-alpha",
            "Cost of transport against alpha (hexapod), beside the paper's Table 2",
            _cot_vs_alpha,
        ),
        (
            "reward-without-survival-vs-alpha",
            "Reward without survival against alpha (hexapod), beside the paper's Table 1",
            _rws_vs_alpha,
        ),
        ("success-rates", "Success rates on navigation and reach", _success_rates),
        (
            "com-phase-portraits",
            "Centre-of-mass phase portraits (hexapod traces)",
            _phase_portraits,
        ),
        (
            "observation-pca",
            "PCA of observations and encoder spikes (PopSAN traces)",
            _observation_pca,
        ),
    ]
    result = []
    for name, title, maker in makers:
        plot_id = f"{board.anchor}-{name}"
        figure, note = maker(board)
        svg = None if figure is None else _svg(figure, plot_id)
        result.append(Plot(plot_id, title, svg, note))
    return result


def _svg(figure: Figure, salt: str) -> str:
    """``figure`` as inline SVG whose ids are prefixed with ``salt``. Text stays ``<text>`` (the
    browser's sans-serif), not glyph outlines: the page is almost half the size, and searchable."""
    buffer = io.StringIO()
    with matplotlib.rc_context({"svg.hashsalt": salt, "svg.fonttype": "none"}):
        figure.savefig(buffer, format="svg", metadata={"Date": None})
    text = buffer.getvalue()
    text = re.sub(r"<metadata>.*?</metadata>", "", text[text.index("<svg") :], flags=re.S)
    # One page holds several SVGs: prefix every id and internal reference with the plot's id;
    # a repeated id (matplotlib names identical raster images alike) gets a number too.
    seen: dict[str, int] = defaultdict(int)

    def unique(match: re.Match) -> str:
        seen[match[1]] += 1
        suffix = "" if seen[match[1]] == 1 else f"-{seen[match[1]]}"
        return f'id="{salt}-{match[1]}{suffix}"'

    text = re.sub(r'\bid="([^"]+)"', unique, text)
    return re.sub(r'(href="|url\()#([^")]+)', lambda m: f"{m[1]}#{salt}-{m[2]}", text)


def _panels(
    count: int, width: float = 4.5, height: float = 3.4, max_cols: int = 3
) -> tuple[Figure, list[Axes]]:
    cols = min(count, max_cols)
    rows = math.ceil(count / cols)
    figure = Figure(figsize=(width * cols, height * rows), layout="constrained")
    axes = figure.subplots(rows, cols, squeeze=False).ravel().tolist()
    for extra in axes[count:]:
        extra.set_visible(False)
    return figure, axes[:count]


def _group(entries: Iterable[dict], key: Callable[[dict], Any]) -> dict[Any, list[dict]]:
    groups: dict[Any, list[dict]] = defaultdict(list)
    for entry in entries:
        groups[key(entry)].append(entry)
    return dict(groups)


def _learning_curves(board: Board) -> tuple[Figure | None, str | None]:
    rows = [e for e in board.rows("measured") if e["metrics"].get("learning_curve")]
    rows = [e for e in rows if e["metrics"]["learning_curve"]["steps"]]
    if not rows:
        return None, "Not drawn: no measured entry has a learning curve."
    # One panel per env and step count: a 200k-step curve beside 20k-step ones would squeeze them.
    groups = _group(rows, lambda e: (_env_label(e), e["steps"]))
    shown = sorted(groups)[:MAX_PANELS]
    figure, axes = _panels(len(shown))
    for ax, (env, steps) in zip(axes, shown, strict=True):
        for entry in groups[env, steps]:
            curve = entry["metrics"]["learning_curve"]
            at, mean, std = (np.asarray(curve[k], dtype=float) for k in ("steps", "mean", "std"))
            style = "-" if entry["spiking"] else "--"
            (line,) = ax.plot(at, mean, style, label=_series_label(entry), marker=".")
            ax.fill_between(at, mean - std, mean + std, alpha=0.2, color=line.get_color())
        ax.set(xlabel="steps", ylabel="eval reward")
        ax.xaxis.set_major_formatter(EngFormatter(sep=""))  # 200k, not 200000 (ticks overlap)
        ax.set_title(f"{_panel_title(groups[env, steps][0])}, {steps:,} steps", fontsize="small")
        ax.legend(fontsize="x-small")
    return figure, _more_note(len(groups))


def _more_note(count: int) -> str | None:
    return (
        f"Only the first {MAX_PANELS} of {count} panels are drawn." if count > MAX_PANELS else None
    )


def _reward_vs_energy(board: Board) -> tuple[Figure | None, str | None]:
    measured = [
        e
        for e in board.rows("measured")
        if e["metrics"]["reward"] is not None and _energy_point(e) is not None
    ]
    if not measured:
        return None, "Not drawn: no measured entry has both a reward and an energy."
    groups = _group(measured, _env_label)
    published = _group(
        (e for e in board.rows("published") if _energy_point(e) is not None), lambda e: e["env_id"]
    )
    shown = sorted(groups)[:MAX_PANELS]
    figure, axes = _panels(len(shown))
    for ax, env in zip(axes, shown, strict=True):
        for entry in groups[env]:
            profile, joules = _energy_point(entry)
            reward = entry["metrics"]["reward"]
            color = _SNN_COLOR if entry["spiking"] else _DNN_COLOR
            ax.errorbar(
                joules,
                reward["mean"],
                yerr=reward["std"] or 0.0,
                fmt="o",
                color=color,
                label=f"{_series_label(entry)} [{profile}]",
            )
        for entry in published.get(groups[env][0]["env_id"], []):
            color = _SNN_COLOR if entry["spiking"] else _DNN_COLOR
            for profile, joules in entry["energy"].items():
                if joules <= 0:
                    continue
                if entry["metrics"]["reward"] is None:
                    ax.axvline(joules, color=color, linestyle=":", linewidth=1)
                    ax.annotate(
                        f"paper: {entry['agent']} on {profile}",
                        (joules, 0.02),
                        xycoords=("data", "axes fraction"),
                        rotation=90,
                        fontsize=6,
                    )
                else:
                    ax.plot(
                        joules,
                        entry["metrics"]["reward"]["mean"],
                        "o",
                        mfc="none",
                        color=color,
                        label=f"{_series_label(entry)} [{profile}]",
                    )
        ax.set_xscale("log")
        low, high = ax.get_xlim()
        ax.set_xlim(low / 3, high * 3)
        ax.xaxis.set_minor_formatter(NullFormatter())
        ax.set(xlabel="energy per inference (J)", ylabel="reward")
        ax.set_title(_panel_title(groups[env][0]), fontsize="small")
        ax.legend(fontsize="x-small")
    figure.suptitle(
        f"SNN (orange) at {SNN_PROFILE}, DNN (blue) at {DNN_PROFILE}; dotted: published energies",
        fontsize="small",
    )
    return figure, _more_note(len(groups))


def _hexapod_rows(board: Board, source: str) -> list[dict]:
    return [
        e
        for e in board.rows(source)
        if e["env_id"] == HEXAPOD_ENV_ID and isinstance(e["env_kwargs"].get("alpha"), int | float)
    ]


def _alpha_plot(
    board: Board, metric: str, ylabel: str, table: str
) -> tuple[Figure | None, str | None]:
    measured, published = _hexapod_rows(board, "measured"), _hexapod_rows(board, "published")
    if not measured and not published:
        return None, f"Not drawn: no {HEXAPOD_ENV_ID} entry with an alpha."
    agents = sorted({e["agent"] for e in measured + published})
    colors = {agent: f"C{i % 10}" for i, agent in enumerate(agents)}
    longest = max((e["steps"] or 0 for e in published), default=0)
    figure = Figure(figsize=(11, 4), layout="constrained")
    left, right = figure.subplots(1, 2, sharey=True)
    for ax, rows, title in (
        (left, measured, "measured"),
        (right, published, f"paper ({table})"),
    ):
        ax.set(title=title, xlabel="alpha", ylabel=ylabel)
        if not rows:
            ax.text(0.5, 0.5, f"no {title} rows", ha="center", transform=ax.transAxes)
            continue
        for label, series in sorted(_group(rows, _series_label).items()):
            series.sort(key=lambda e: e["env_kwargs"]["alpha"])
            alphas = [e["env_kwargs"]["alpha"] for e in series]
            values = [e["metrics"].get(metric) for e in series]
            first = series[0]
            style = "-o" if first["spiking"] else "--s"
            color = colors[first["agent"]]
            shorter = first["source"] == "published" and (first["steps"] or 0) < longest
            mean = [np.nan if v is None else v["mean"] for v in values]
            std = [0.0 if v is None or v["std"] is None else v["std"] for v in values]
            ax.errorbar(
                alphas,
                mean,
                yerr=std,
                fmt=style,
                label=label,
                markersize=4,
                color=color,
                alpha=0.45 if shorter else 1.0,
            )
            missing = [a for a, v in zip(alphas, values, strict=True) if v is None]
            ax.plot(missing, [0.0] * len(missing), "x", color=color, markersize=8)
        ax.legend(fontsize="xx-small", ncol=2)
    figure.suptitle(
        "one colour per agent; solid: SNN, dashed: DNN; faint: the paper's shorter training; "
        "x at zero: no value (did not walk)",
        fontsize="small",
    )
    return figure, None if measured else "No measured hexapod rows yet: the paper's side only."


def _cot_vs_alpha(board: Board) -> tuple[Figure | None, str | None]:
    return _alpha_plot(board, "paper_cot", "cost of transport (the paper's formula)", "Table 2")


def _rws_vs_alpha(board: Board) -> tuple[Figure | None, str | None]:
    return _alpha_plot(board, "reward_without_survival", "reward without survival", "Table 1")


def _success_rates(board: Board) -> tuple[Figure | None, str | None]:
    rows = [
        e
        for e in board.data["entries"]
        if e["env_id"].startswith(SUCCESS_ENV_PREFIXES) and e["metrics"]["success_rate"]
    ]
    if not any(e["source"] == "measured" for e in rows):
        return None, "Not drawn: no measured navigation or reach entry has a success rate."
    groups = _group(rows, _env_label)
    shown = sorted(groups)[:MAX_PANELS]
    tallest = max(len(groups[env]) for env in shown)
    figure, axes = _panels(len(shown), width=8.0, height=1.2 + 0.22 * tallest, max_cols=1)
    for ax, env in zip(axes, shown, strict=True):
        series = sorted(groups[env], key=lambda e: (e["source"], _agent_label(e)))
        for i, entry in enumerate(series):
            rate = entry["metrics"]["success_rate"]
            color = _SNN_COLOR if entry["spiking"] else _DNN_COLOR
            published = entry["source"] == "published"
            ax.barh(
                i,
                rate["mean"],
                xerr=rate["std"] or 0.0,
                color="white" if published else color,
                edgecolor=color,
                hatch="//" if published else None,
            )
        ax.set_yticks(range(len(series)), [_series_label(e) for e in series], fontsize=6)
        ax.set(xlabel="success rate", xlim=(0, 1.05))
        ax.set_title(_panel_title(series[0]), fontsize="small")
    figure.suptitle("SNN orange, DNN blue; hatched: published", fontsize="small")
    return figure, _more_note(len(groups))


def _traces(
    board: Board,
    needed: Sequence[tuple[str, ...]],
    optional: Sequence[tuple[str, ...]] = (),
    limit: int = MAX_PANELS,
    order: Callable[[dict], Any] = lambda e: (e["source"], _display_order(e)),
) -> tuple[list[tuple[dict, dict[tuple[str, ...], np.ndarray]]], int, list[str]]:
    """In ``order``, the first ``limit`` entries whose trace has every field of ``needed``
    (paths into the trace's JSON, and what it has of ``optional``) as float arrays with one
    row per step; how many entries have such a trace; and notes on the traces that are named
    but missing, unreadable or malformed."""
    found, count, problems = [], 0, []
    for entry in sorted(board.data["entries"], key=order):
        name = entry.get("trace")
        if not name:
            continue
        trace = board.trace(name)
        if isinstance(trace, str):
            problems.append(f"{entry['key']}: trace {name} unreadable ({trace})")
            continue
        if not all(_dig(trace, path) is not None for path in needed):
            continue
        count += 1
        if len(found) == limit:
            continue
        try:
            fields = {
                path: np.asarray(_dig(trace, path), dtype=float)
                for path in (*needed, *optional)
                if _dig(trace, path) is not None
            }
        except (ValueError, TypeError) as error:
            problems.append(f"{entry['key']}: trace {name} malformed ({error})")
            count -= 1
            continue
        found.append((entry, fields))
    return found, count, problems


def _dig(data: Any, path: Sequence[str]) -> Any:
    """``data[path[0]][path[1]]...``, or None where a level is missing."""
    for key in path:
        if not isinstance(data, Mapping) or key not in data:
            return None
        data = data[key]
    return data


def _trace_note(problems: Sequence[str]) -> str | None:
    return "Skipped: " + "; ".join(problems) if problems else None


def _thin(array: np.ndarray) -> np.ndarray:
    if len(array) <= MAX_POINTS:
        return array
    return array[np.linspace(0, len(array) - 1, MAX_POINTS).astype(int)]


def _phase_portraits(board: Board) -> tuple[Figure | None, str | None]:
    found, count, problems = _traces(
        board,
        (_HEIGHT, _VELOCITY),
        order=lambda e: (e["env_kwargs"].get("alpha") != PHASE_ALPHA, _display_order(e)),
    )
    if not found:
        reason = "Not drawn: no entry has a trace with com.height_m and com.vertical_velocity_m_s."
        return None, " ".join(filter(None, (reason, _trace_note(problems))))
    drawable = []
    for entry, trace in found:
        height, velocity = trace[_HEIGHT], trace[_VELOCITY]
        if height.ndim == 1 and height.shape == velocity.shape and len(height) >= 2:
            drawable.append((entry, trace))
        else:
            problems.append(
                f"{entry['key']}: com.height_m and com.vertical_velocity_m_s must be "
                "equal-length lists of at least 2 numbers"
            )
    found = drawable
    if not found:
        return None, _trace_note(problems)
    shown = found
    figure, axes = _panels(len(shown), width=3.6, height=3.2)
    for ax, (entry, trace) in zip(axes, shown, strict=True):
        height, velocity = _thin(trace[_HEIGHT]), _thin(trace[_VELOCITY])
        color = _SNN_COLOR if entry["spiking"] else _DNN_COLOR
        ax.plot(height, velocity, linewidth=0.6, color=color)
        ax.set(
            title=f"{_series_label(entry)}\n{_panel_title(entry)}",
            xlabel="torso height z (m)",
            ylabel="dz/dt (m/s)",
        )
        ax.title.set_fontsize("x-small")
    return figure, " ".join(filter(None, (_more_note(count), _trace_note(problems)))) or None


_HEIGHT = ("com", "height_m")
_VELOCITY = ("com", "vertical_velocity_m_s")
_PCA_PANELS = (
    ("raw", "(a) raw observations"),
    ("untrained", "(b) untrained encoder"),
    ("encoded", "(c) trained encoder"),
)


def _observation_pca(board: Board) -> tuple[Figure | None, str | None]:
    found, count, problems = _traces(
        board,
        (("pca", "raw", "components"), ("pca", "encoded", "components")),
        optional=[
            ("pca", part, field)
            for part, _ in _PCA_PANELS
            for field in ("components", "explained_variance_ratio")
        ],
        limit=MAX_PCA_CELLS,
    )
    if not found:
        reason = "Not drawn: no entry has a trace with pca.raw and pca.encoded components."
        return None, " ".join(filter(None, (reason, _trace_note(problems))))
    panels = [
        (p, t) for p, t in _PCA_PANELS if any(("pca", p, "components") in f for _, f in found)
    ]
    figure = Figure(figsize=(3.8 * len(panels), 3.6 * len(found)), layout="constrained")
    axes = figure.subplots(len(found), len(panels), squeeze=False)
    for row, (entry, trace) in zip(axes, found, strict=True):
        for ax, (part, title) in zip(row, panels, strict=True):
            ax.set_title(
                f"{title}\n{_series_label(entry)}\n{_panel_title(entry)}", fontsize="x-small"
            )
            points = trace.get(("pca", part, "components"))
            if points is None:
                ax.text(0.5, 0.5, "not in the trace", ha="center", transform=ax.transAxes)
                continue
            if points.ndim != 2 or not points.size:
                ax.text(0.5, 0.5, "no components per step", ha="center", transform=ax.transAxes)
                continue
            points = _thin(points)
            if points.shape[1] < 2:
                points = np.hstack([points, np.zeros((len(points), 2 - points.shape[1]))])
            ax.scatter(
                points[:, 0],
                points[:, 1],
                c=np.arange(len(points)),
                s=3,
                cmap="viridis",
                rasterized=True,
            )
            ratio = trace.get(("pca", part, "explained_variance_ratio"))
            labels = [f"PC {i + 1}" for i in range(2)]
            if ratio is not None and ratio.size >= 2:
                labels = [
                    f"{label} ({100 * r:.0f}%)" for label, r in zip(labels, ratio, strict=False)
                ]
            ax.set(xlabel=labels[0], ylabel=labels[1])
    note = "Colour: step in the episode."
    if len(panels) < len(_PCA_PANELS):
        note += " No trace has the untrained encoder's components (pca.untrained)."
    if count > len(found):
        note += f" Only the first {len(found)} of {count} cells with a trace are drawn."
    return figure, " ".join(filter(None, (note, _trace_note(problems))))
