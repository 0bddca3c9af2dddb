"""report.html in a real browser: headless Chromium at a desktop's 1280 px and a phone's 375 px.

A script in the page measures the layout: nothing is wider than the viewport (wide tables
scroll inside their own box), no caption is cut, numbers are right-aligned and text left.
Screenshots are kept in the folder named by TUKTUK_SCREENSHOTS (else the test's tmp folder).
Skipped only where Chromium is missing and CI is unset.
"""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest

from tests.support.chromium_page import Chromium, chromium_path
from tests.support.hostile_session import write_hostile_session

from tuktuk_tui.bundle.writer import make_report, write_bundle  # noqa: E402

CHROMIUM = chromium_path()
pytestmark = pytest.mark.skipif(CHROMIUM is None and not os.environ.get("CI"),
                                reason="Chromium is not installed (CI installs Debian's chromium)")

#: Measures the page; returns what is wrong and what was seen.
LAYOUT_CHECK = r"""
(() => {
  const vw = document.documentElement.clientWidth;
  const problems = [];
  const doc = document.documentElement;
  if (doc.scrollWidth > vw + 1) problems.push(`page is ${doc.scrollWidth} px wide in ${vw} px`);
  for (const el of document.body.querySelectorAll("*")) {
    if (el.closest(".scroll") && !el.classList.contains("scroll")) continue;  // inside its box
    const r = el.getBoundingClientRect();
    if (r.width > 0 && (r.right > vw + 1 || r.left < -1))
      problems.push(`${el.tagName.toLowerCase()}#${el.id} spans ${r.left | 0}..${r.right | 0} px`);
  }
  const captions = [...document.querySelectorAll(".caption, figcaption")];
  for (const cap of captions) {
    const r = cap.getBoundingClientRect();
    if (cap.scrollWidth > cap.clientWidth + 1 || cap.scrollHeight > cap.clientHeight + 1)
      problems.push(`caption ${cap.id} overflows its own box`);
    for (let a = cap.parentElement; a && a !== document.body; a = a.parentElement) {
      if (getComputedStyle(a).overflowX === "visible") continue;
      const b = a.getBoundingClientRect();
      if (r.left < b.left - 1 || r.right > b.right + 1 || r.bottom > b.bottom + 1)
        problems.push(`caption ${cap.id} is cut by ${a.tagName.toLowerCase()}.${a.className}`);
    }
  }
  const align = (sel) => { const el = document.querySelector(sel);
                           return el ? getComputedStyle(el).textAlign : null; };
  const scrolling = [...document.querySelectorAll(".scroll")]
    .filter((s) => s.scrollWidth > s.clientWidth + 1)
    .map((s) => (s.querySelector("table") || s.closest("figure")).id);
  const headers = [...document.querySelectorAll("#comfort th")].map((th) => th.textContent);
  const captionText = Object.fromEntries(captions.filter((c) => c.id)
    .map((c) => [c.id, c.textContent]));
  return {vw, problems, scrolling, headers, captionText,
          numberAlign: align("#comfort tbody tr td:nth-child(12)"),
          textAlign: align("#comfort tbody tr td:nth-child(13)"),  // the label, beside a_v
          images: [...document.images].map((i) => [!!i.closest(".scroll"),
                                                   i.getBoundingClientRect().width])};
})()
"""


@pytest.fixture(scope="module")
def bundle(tmp_path_factory):
    rec = write_hostile_session(tmp_path_factory.mktemp("rec") / "2026-01-05_tuk-tuk_hostile")
    report = make_report(rec, generated_at="2026-01-05T12:00:00Z")
    out = tmp_path_factory.mktemp("bundle") / "report"
    write_bundle(report, out, ("md", "html", "json"))
    return out


@pytest.fixture(scope="module")
def browser():
    if CHROMIUM is None:
        pytest.fail("CI is set but Chromium is not installed: .ci/run installs Debian's chromium")
    with Chromium(CHROMIUM) as chromium:
        yield chromium


def _shots(tmp_path: Path) -> Path:
    folder = Path(os.environ.get("TUKTUK_SCREENSHOTS") or tmp_path)
    folder.mkdir(parents=True, exist_ok=True)
    return folder


@pytest.mark.parametrize("width,height,mobile", [(1280, 900, False), (375, 812, True)])
def test_report_html_fits_the_viewport(bundle, browser, tmp_path, width, height, mobile):
    browser.open(bundle / "report.html", width, height, mobile)
    seen = browser.evaluate(LAYOUT_CHECK)
    shots = _shots(tmp_path)
    browser.screenshot(shots / f"report-{width}px-full.png")
    for anchor in ("cap-comfort", "fig-comfort", "fig-segments", "cap-modal"):
        browser.evaluate(f"document.getElementById('{anchor}').scrollIntoView()")
        browser.screenshot(shots / f"report-{width}px-{anchor}.png", full_page=False)
    assert seen["vw"] == width
    assert seen["problems"] == [], json.dumps(seen["problems"][:10])
    # The comfort table is wider than either screen: it scrolls in its box, the page does not.
    assert "comfort" in seen["scrolling"]
    assert "a_v (m/s²)" in seen["headers"]
    assert "speed (km/h)" in seen["headers"] and "a_wz" not in seen["headers"]
    assert seen["numberAlign"] == "right" and seen["textAlign"] == "left"
    caption = seen["captionText"]["cap-comfort"]
    assert caption.startswith("Comfort of the whole recording and per lap")
    assert caption.rstrip().endswith("(tables/comfort.csv)")
    # Figures shrink to the column, never wider than the screen; the two-column segment grid
    # keeps a readable size and scrolls in its box on a phone.
    assert all(0 < shown <= width for boxed, shown in seen["images"] if not boxed)
    assert [boxed for boxed, _ in seen["images"]].count(True) == 1
    assert len(seen["images"]) == 6


def test_hostile_labels_stay_text_in_the_browser(bundle, browser):
    browser.open(bundle / "report.html", 1280, 900, False)
    found = browser.evaluate(
        "({scripts: document.scripts.length, frames: document.querySelectorAll('iframe').length,"
        " images: [...document.images].filter((i) => !i.src.startsWith('data:')).length,"
        " links: document.links.length,"
        " shown: document.body.textContent.includes('<img src=x onerror=alert(1)>')})")
    assert found == {"scripts": 0, "frames": 0, "images": 0, "links": 0, "shown": True}
