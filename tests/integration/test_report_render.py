"""Report rendering: the HTML carries every checklist item and the geometry numbers and works
offline (images inlined); the PDF is a valid multi-page PDF; the templates ship in the package
(so a non-editable install finds them) and the top-level templates/ is the same directory.
"""

from __future__ import annotations

import fnmatch
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from embank_design.cli import app
from embank_design.report.checklist import ITEMS
from embank_design.report.context import build_context
from embank_design.report.render import TEMPLATE_DIR, render_html, write_pdf
from embank_design.report.site import load_site

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "unit"))
sys.path.insert(0, str(Path(__file__).resolve().parent))
from test_charts import fixture_basis  # noqa: E402
from test_report_context import SITE, sizing_fixture  # noqa: E402

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def html() -> str:
    ctx = build_context(sizing_fixture(), SITE, date="2024-01-01 00:00 UTC", version="test")
    return render_html(ctx)


def test_html_has_every_checklist_item_and_the_geometry(html):
    for item in ITEMS:
        assert item in html, item
    for number in ("3.60 m", "3.10 m", "6.16 m", "4.03 m", "2.50 m", "67°", "1.61"):
        assert number in html, number
    assert "not available" in html  # no validation / gap files given
    assert "Page " not in html or "counter(page)" in html  # page numbers come from the CSS


def test_html_is_one_offline_file(tmp_path):
    data = tmp_path / "data"
    fixture_basis(data)
    # 1500 kJ: E_d = 1926 kJ is inside the fixture basis (up to 2000 kJ; beyond it `size` exits 2)
    res = CliRunner().invoke(app, ["report", "--energy", "1500", "--site", str(REPO / "data/sites/example.toml"),
                                   "--format", "html", "--data-dir", str(data), "--out", str(tmp_path / "r")])
    assert res.exit_code == 0, res.output
    text = (tmp_path / "r" / "report.html").read_text()
    assert text.count("data:image/png;base64,") >= 4  # section, parity and the marked charts
    assert not re.search(r'<(img|link|script)[^>]+(src|href)="(?!data:)', text)  # nothing to fetch
    assert "Rockfall protection embankment, provincial road" in text  # project from the site file


def test_pdf_is_valid_and_multi_page(html, tmp_path):
    pdf = write_pdf(html, tmp_path / "r.pdf").read_bytes()
    assert pdf.startswith(b"%PDF-") and pdf.rstrip().endswith(b"%%EOF")
    pdfinfo = shutil.which("pdfinfo")
    if pdfinfo:  # poppler reads it back: a valid PDF, and how many pages
        info = subprocess.run([pdfinfo, str(tmp_path / "r.pdf")], capture_output=True, text=True, check=True)
        n_pages = int(re.search(r"Pages:\s+(\d+)", info.stdout).group(1))
    else:
        import weasyprint
        n_pages = len(weasyprint.HTML(string=html).render().pages)
    assert n_pages >= 4, n_pages


def test_bad_inputs_exit_2_with_one_line(tmp_path):
    r = CliRunner().invoke(app, ["report", "--energy", "-5", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "energy=-5" in r.output
    r = CliRunner().invoke(app, ["report", "--energy", "100", "--format", "docx", "--out", str(tmp_path)])
    assert r.exit_code == 2 and "format='docx'" in r.output
    r = CliRunner().invoke(app, ["report", "--energy", "100", "--site", str(tmp_path / "none.toml"),
                                 "--out", str(tmp_path)])
    assert r.exit_code == 2 and "site=" in r.output


def test_example_site_file_loads():
    site = load_site(REPO / "data/sites/example.toml")
    assert site.design_block["energy_kJ"] == 3000 and site.project["name"]


def test_templates_ship_inside_the_package():
    # the canonical files live in the package (package-data), top-level templates/ is a symlink to them
    assert TEMPLATE_DIR == REPO / "src/embank_design/templates"
    top = REPO / "templates"
    assert top.resolve() == TEMPLATE_DIR.resolve()
    files = [p.relative_to(TEMPLATE_DIR.parent).as_posix() for p in TEMPLATE_DIR.rglob("*") if p.is_file()]
    assert "templates/report.html.j2" in files and "templates/report.css" in files
    text = (REPO / "pyproject.toml").read_text()
    patterns = re.search(r'embank_design = \[(.*?)\]', text.split("[tool.setuptools.package-data]")[1]).group(1)
    globs = [g.strip().strip('"') for g in patterns.split(",")]
    for f in files:  # every template file is matched by a package-data glob
        assert any(fnmatch.fnmatch(f, g) for g in globs), f


def test_layout_rules_keep_tables_and_bars_whole_and_freeboard_is_named_once_each():
    # issue 25 item 8 (a stated check of the print rules; the page images are not compared)
    css = (TEMPLATE_DIR / "report.css").read_text()
    assert "table.data, table.headline, table.checklist { break-inside: avoid; }" in css
    assert "td.util { white-space: nowrap; }" in css                    # the % stays with its bar
    assert "section.page { break-before: auto; }" in css                 # no forced half-empty pages
    assert 'class="util"' in (TEMPLATE_DIR / "partials" / "design.html.j2").read_text()
    ctx = build_context(sizing_fixture(), SITE, date="2024-01-01 00:00 UTC", version="test")
    labels = [r[0] for r in ctx["inputs"] + ctx["geometry"]]
    assert "Freeboard required (above the impact point)" in labels and "Freeboard provided H − h" in labels
    assert "Freeboard" not in labels
