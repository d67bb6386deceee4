"""Rendering: jinja2 templates (shipped in the package, StrictUndefined) → one offline HTML file
(images inlined as base64) → WeasyPrint PDF from the same HTML."""

from __future__ import annotations

import base64
import io
from pathlib import Path

import jinja2

TEMPLATE_DIR = Path(__file__).resolve().parent.parent / "templates"
REPORT_TEMPLATE = "report.html.j2"


def environment(template_dir: Path = TEMPLATE_DIR) -> jinja2.Environment:
    return jinja2.Environment(loader=jinja2.FileSystemLoader(str(template_dir)),
                              undefined=jinja2.StrictUndefined, autoescape=True,
                              trim_blocks=True, lstrip_blocks=True)


def png_data_uri(fig) -> str:
    """A matplotlib figure as a PNG data URI (the HTML then works offline as one file)."""
    from embank_design.plots import style

    buf = io.BytesIO()
    with style.style_context():
        fig.savefig(buf, format="png", dpi=style.PNG_DPI)
    return "data:image/png;base64," + base64.b64encode(buf.getvalue()).decode("ascii")


def render_html(context: dict, template_dir: Path = TEMPLATE_DIR) -> str:
    env = environment(template_dir)
    css = (template_dir / "report.css").read_text(encoding="utf-8")
    return env.get_template(REPORT_TEMPLATE).render(css=css, **context)


class PdfEngineMissing(RuntimeError):
    """WeasyPrint (the PDF engine) or the system libraries it needs (Pango) cannot be loaded."""


def pdf_engine():
    """The weasyprint module, or PdfEngineMissing in one line saying how to get it."""
    try:
        import weasyprint
    except (ImportError, OSError) as e:
        first = (str(e).splitlines() or [type(e).__name__])[0][:160]
        raise PdfEngineMissing(
            f"format=pdf needs the PDF engine WeasyPrint, which cannot be loaded ({first}): "
            "pip install weasyprint (and the Pango library: apt-get install libpango-1.0-0 "
            "libpangoft2-1.0-0), or use --format html") from None
    return weasyprint


def write_pdf(html: str, path: Path) -> Path:
    """PDF from the report HTML (WeasyPrint; A4, page numbers and title block from the CSS)."""
    pdf_engine().HTML(string=html, base_url=str(TEMPLATE_DIR)).write_pdf(str(path))
    return Path(path)
