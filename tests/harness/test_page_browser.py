"""The results page opens in a real browser: headless Chromium loads the page rendered from the
committed leaderboards, logs no console error, and every plot the page lists is in its DOM.

Skipped only where no Chromium is installed (``.ci/run`` installs Debian's ``chromium``).
"""

from __future__ import annotations

import re
import shutil
import subprocess
from pathlib import Path

import pytest

from snn_bench.boards import board_file as leaderboard
from snn_bench.boards import page as render
from snn_bench.boards import paper_rows

ROOT = Path(__file__).resolve().parents[2]
BOARDS = sorted((ROOT / "leaderboards").glob("*.json"))
CHROMIUM_FLAGS = (
    "--headless",
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
    "--enable-logging=stderr",
    "--v=0",
)


def _chromium() -> str:
    for name in ("chromium", "chromium-browser", "google-chrome"):
        found = shutil.which(name)
        if found:
            return found
    pytest.skip("no Chromium on this machine")


def _open(page: Path, tmp_path: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run(
        [
            _chromium(),
            *CHROMIUM_FLAGS,
            f"--user-data-dir={tmp_path / 'profile'}",
            *extra,
            page.as_uri(),
        ],
        capture_output=True,
        text=True,
        timeout=120,
    )


@pytest.mark.skipif(not BOARDS, reason="no leaderboard committed yet")
def test_results_page_opens_with_every_plot_and_no_console_error(tmp_path):
    _, page = render.render(BOARDS, tmp_path)
    source = page.read_text()
    figures = re.findall(r'<figure class="plot" id="([^"]+)"', source)
    assert figures, "the page has no plot"
    dom = _open(page, tmp_path, "--dump-dom")
    assert dom.returncode == 0, dom.stderr[-2000:]
    for figure in figures:
        pattern = rf'<figure class="plot" id="{re.escape(figure)}">.*?</figure>'
        match = re.search(pattern, dom.stdout, re.S)
        assert match, f"plot {figure} is not in the page the browser built"
        assert "<svg" in match.group(0), f"plot {figure} has no drawing"
    console = [line for line in dom.stderr.splitlines() if "CONSOLE" in line]
    assert not console, console
    shot = _open(page, tmp_path, f"--screenshot={tmp_path / 'page.png'}", "--window-size=1280,2400")
    assert shot.returncode == 0 and (tmp_path / "page.png").stat().st_size > 10_000


def test_readme_results_section_is_written_by_the_render_command(tmp_path):
    board = tmp_path / "quick.json"
    leaderboard.merge(board, paper_rows.published_entries("navigation"), "quick", "paper")
    readme = tmp_path / "README.md"
    readme.write_text(
        f"# x\n\n## Results\n\n{render.README_BEGIN}\nold\n{render.README_END}\n\nend\n"
    )
    render.update_readme(readme, [board])
    text = readme.read_text()
    assert "old" not in text and text.endswith(f"{render.README_END}\n\nend\n")
    assert "### Suite `quick`" in text and "#### Published (from the papers)" in text
    assert "198" in text or "0.99" in text  # SDDPG's 198 / 200 in Gazebo
    readme.write_text("no markers\n")
    with pytest.raises(leaderboard.LeaderboardError, match="results:begin"):
        render.update_readme(readme, [board])
