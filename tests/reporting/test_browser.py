"""The HTML report in a real browser: headless Chromium (Debian's `chromium`) renders it with
its plots and no console messages, a screenshot at 1280 px and a printed A4 PDF are made, and
no element overflows its container, on screen at 1280 px or in the print layout at A4's
printable width (issue 12, item 5)."""

import os
import shutil
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
CHROMIUM = shutil.which("chromium")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--enable-logging=stderr", "--v=0"]

if CHROMIUM is None and os.environ.get("CI"):
    raise RuntimeError("CI must install Debian's chromium (see .ci/run)")
pytestmark = pytest.mark.skipif(CHROMIUM is None, reason="Debian's chromium is not installed")


def chromium(page: Path, profile: Path, *extra: str) -> subprocess.CompletedProcess:
    return subprocess.run([CHROMIUM, *FLAGS, f"--user-data-dir={profile}", *extra,
                           page.as_uri()], capture_output=True, text=True, timeout=120)


def console_messages(stderr: str) -> list[str]:
    return [line for line in stderr.splitlines() if ":CONSOLE" in line]


def test_console_check_catches_an_error(tmp_path):
    """The console check can fail: a page that logs an error is caught."""
    page = tmp_path / "noisy.html"
    page.write_text("<html><body><script>console.error('marker-42')</script></body></html>")
    result = chromium(page, tmp_path / "profile", "--dump-dom")
    assert any("marker-42" in line for line in console_messages(result.stderr))


STUDIES = sorted(path.name for path in (ROOT / "reports").iterdir() if path.is_dir())
A4_PRINTABLE_PX = 703  # 210 mm less the 12 mm margins of the page's @page rule, at 96 px/in
OVERFLOW_CHECK = """<script>
window.addEventListener('load', () => {
  const found = [];
  for (const el of document.body.querySelectorAll('*')) {
    if (el.closest('svg') && el.tagName.toLowerCase() !== 'svg') continue;
    const box = el.getBoundingClientRect(), outer = el.parentElement.getBoundingClientRect();
    const scrolls = el.clientWidth > 0 && el.scrollWidth > el.clientWidth + 1
                    && getComputedStyle(el).overflowX !== 'visible';
    if (scrolls || box.right > outer.right + 1)
      found.push(el.tagName + '.' + el.className + ' ' + Math.round(box.width) + 'px in '
                 + el.parentElement.tagName + ' ' + Math.round(outer.width) + 'px');
  }
  document.body.setAttribute('data-overflow', found.length ? found.join(' | ') : 'none');
});
</script>"""


def overflowing(page: Path, tmp_path: Path, width: int, print_layout: bool) -> str:
    """'none', or the elements of ``page`` that overflow their container at ``width`` px (in
    the print layout: its @media print rules applied on screen)."""
    html = page.read_text(encoding="utf-8")
    if print_layout:
        html = html.replace("@media print", "@media all")
    probe = tmp_path / f"probe-{width}-{print_layout}.html"
    probe.write_text(html.replace("</body>", OVERFLOW_CHECK + "</body>"), encoding="utf-8")
    dom = chromium(probe, tmp_path / "profile-probe", "--dump-dom", f"--window-size={width},900")
    assert dom.returncode == 0
    marker = 'data-overflow="'
    start = dom.stdout.index(marker) + len(marker)
    return dom.stdout[start:dom.stdout.index('"', start)]


def test_overflow_check_catches_a_wide_table(tmp_path):
    """The overflow check can fail: a report read on a 600 px screen scrolls its tables."""
    page = ROOT / "reports" / "procurement_spinner" / "report.html"
    assert "DIV.scroll" in overflowing(page, tmp_path, 600, print_layout=False)


@pytest.mark.parametrize("study", STUDIES)
@pytest.mark.slow
def test_nothing_overflows_at_1280_px_or_on_a4(tmp_path, study):
    page = ROOT / "reports" / study / "report.html"
    assert overflowing(page, tmp_path, 1280, print_layout=False) == "none"
    assert overflowing(page, tmp_path, A4_PRINTABLE_PX + 15, print_layout=True) == "none"
    pdf = tmp_path / f"{study}.pdf"
    result = chromium(page, tmp_path / "profile-pdf", f"--print-to-pdf={pdf}",
                      "--no-pdf-header-footer")
    assert result.returncode == 0
    data = pdf.read_bytes()
    assert data[:5] == b"%PDF-" and data.count(b"/Type /Page") >= 1
    assert b"/MediaBox [0 0 594.9" in data and b" 841.9" in data  # A4: 210 × 297 mm in pt


@pytest.mark.parametrize("study, plots", [("lever_arm_tradeoff", 8), ("fig3_region", 1),
                                          ("procurement_spinner", 2), ("layouts_compared", 2)])
@pytest.mark.slow
def test_report_renders_in_chromium(tmp_path, study, plots):
    page = ROOT / "reports" / study / "report.html"
    dom = chromium(page, tmp_path / "profile", "--dump-dom")
    assert dom.returncode == 0
    assert dom.stdout.count("<svg") == plots
    assert "<table>" in dom.stdout and "<h1>" in dom.stdout
    assert console_messages(dom.stderr) == []
    shot = tmp_path / f"{study}.png"
    result = chromium(page, tmp_path / "profile2", f"--screenshot={shot}",
                      "--window-size=1280,2400", "--hide-scrollbars")
    assert result.returncode == 0 and console_messages(result.stderr) == []
    data = shot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000  # a page, not a blank


EXPLORERS = sorted(str(path.relative_to(ROOT / "reports"))
                   for path in (ROOT / "reports").glob("*/explore_*.html"))


@pytest.mark.parametrize("explorer", EXPLORERS)
@pytest.mark.slow
def test_committed_explorers_fit_1280_px_and_run_quietly(tmp_path, explorer):
    """Each committed page to explore: nothing overflows at 1280 px, its script runs with no
    console message, and it has shown a point (its status filled in)."""
    page = ROOT / "reports" / explorer
    assert overflowing(page, tmp_path, 1280, print_layout=False) == "none"
    dom = chromium(page, tmp_path / "profile", "--dump-dom")
    assert dom.returncode == 0 and console_messages(dom.stderr) == []
    assert '<p class="lead" id="status"></p>' not in dom.stdout  # the script filled it


def test_there_are_committed_explorers():
    assert len(EXPLORERS) == 3  # the lever-arm study's three sweeps
