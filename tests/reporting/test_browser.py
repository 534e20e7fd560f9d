"""The HTML report in a real browser: headless Chromium (Debian's `chromium`) renders it with
its plots and no console messages, and a screenshot is kept under the test's folder."""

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


@pytest.mark.parametrize("study, plots", [("lever_arm_tradeoff", 4), ("fig3_region", 1),
                                          ("procurement_spinner", 1), ("layouts_compared", 2)])
def test_report_renders_in_chromium(tmp_path, study, plots):
    page = ROOT / "reports" / study / "report.html"
    dom = chromium(page, tmp_path / "profile", "--dump-dom")
    assert dom.returncode == 0
    assert dom.stdout.count("<svg") == plots
    assert "<table>" in dom.stdout and "<h1>" in dom.stdout
    assert console_messages(dom.stderr) == []
    shot = tmp_path / f"{study}.png"
    result = chromium(page, tmp_path / "profile2", f"--screenshot={shot}",
                      "--window-size=1200,2400", "--hide-scrollbars")
    assert result.returncode == 0 and console_messages(result.stderr) == []
    data = shot.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 20_000  # a page, not a blank
