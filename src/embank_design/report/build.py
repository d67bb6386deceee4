"""`embank-design report`: size the embankment, draw its section and charts, build the context,
render HTML and/or PDF. The only module of `report` that reads files and calls the sizing."""

from __future__ import annotations

import time
from pathlib import Path

from embank_design import __version__
from embank_design.config import SpecError
from embank_design.design.sizing import layered_section
from embank_design.plots import charts as ch
from embank_design.plots import inputs, style
from embank_design.plots.section import plot_section
from embank_design.plots.sizing_source import load_basis, sizing_function
from embank_design.report.context import build_context
from embank_design.report.provenance import provenance_rows, read_json
from embank_design.files import check_out_dir
from embank_design.report.render import pdf_engine, png_data_uri, render_html, write_pdf
from embank_design.report.site import Site, load_site

FORMATS = ("html", "pdf", "both")


def site_for(site_path: str | Path | None, energy_kJ: float | None, mass_kg: float | None,
             velocity_m_s: float | None, shape: str | None, impact_height_m: float | None) -> Site:
    """The site file with the command's options on top; the design energy must be known."""
    site = load_site(site_path).with_overrides(
        "design_block", energy_kJ=energy_kJ, mass_kg=mass_kg, velocity_m_s=velocity_m_s, shape=shape,
        passing_height_m=impact_height_m)
    if site.design_block.get("energy_kJ") is None:
        raise SpecError("energy=None: give --energy KJ (valid range (0, 100000] kJ) or energy_kJ in the site file")
    return site


def size_for_site(site: Site, data_dir: Path) -> dict:
    b, e = site.design_block, site.embankment
    fn = sizing_function(data_dir, factors=site.factors, mass_kg=b.get("mass_kg"),
                         velocity_m_s=b.get("velocity_m_s"), shape=b.get("shape"),
                         impact_height_m=b.get("passing_height_m"), freeboard_m=b.get("freeboard_m"),
                         face_angle_deg=e.get("face_angle_deg"))
    return fn(float(b["energy_kJ"]))


def section_figure(sizing: dict):
    geo = sizing["geometry"]
    g = layered_section(geo["height_m"], geo["base_width_m"], geo["uphill_face_deg"], geo["downhill_face_deg"])
    pred = sizing.get("predicted", {})
    fig, (ax,) = style.new_figure(aspect=0.55)
    plot_section(ax, g, geo["impact_height_m"], sizing.get("block_size_m"), sizing.get("shape", "cubic"),
                 penetration_m=pred.get("uphill_penetration_upper_m"),
                 bulging_m=pred.get("downhill_displacement_upper_m"))
    fig.legend(*ax.get_legend_handles_labels(), loc="outside lower center", ncols=3, fontsize=7)
    return fig


def report_charts(sizing: dict, site: Site, data: ch.ChartData) -> list[dict]:
    """The design charts with this design marked; an unavailable chart says which input is missing."""
    pred = sizing.get("predicted", {})
    e_d = sizing["design_energy_kJ"]
    sph = sizing["geometry"]["sp_over_h"]
    mark = {"energy_kJ": e_d, **pred, "label": f"this design (E_d = {e_d:.0f} kJ)",
            "mass_kg": sizing.get("design_mass_kg"), "shape": sizing.get("shape", "cubic"), "sp_over_h": sph}
    b = site.design_block
    specs = [
        ("Displacement vs energy per block mass and shape",
         "Campaign runs (points) and each group's fitted law (lines, dotted beyond the fitted range) at the "
         "campaign sp/h nearest to this design; in red, the law at this design's own block and sp/h "
         "(interpolated as the sizing does) with its upper bound, and the star at E_d.",
         lambda notes: ch.displacement_vs_energy(data, notes, mark=mark, sp_over_h=sph)),
        ("Penetration and bulging vs energy for several sp/h",
         "Effect of the section thickness at the impact point (as in Oggeri, Vinai & Ronco 2021, Fig. 4 left).",
         lambda notes: ch.response_vs_sph(data, notes, mark=mark)),
        ("Critical energy vs sp/h",
         "Bars: bracket between the highest holding and the lowest failing run; open markers: the "
         "bracket's estimate; triangles: bounds where no run (or every run) failed; star: this design's "
         "sp/h and E_d.",
         lambda notes: ch.critical_vs_sph(data, notes, mark={"sp_over_h": sph, "energy_kJ": e_d})),
        ("Sizing chart",
         "Smallest passing section per design energy with this design's block, impact height and factors.",
         lambda notes: ch.sizing(data, notes, mark={"design_energy_kJ": e_d, "label": "this design"},
                                 size_fn=sizing_function(
                                     data.data_dir, factors=site.factors, mass_kg=b.get("mass_kg"),
                                     shape=b.get("shape"), impact_height_m=b.get("passing_height_m"),
                                     freeboard_m=b.get("freeboard_m"),
                                     face_angle_deg=site.embankment.get("face_angle_deg")),
                                 energies_kJ=_energy_grid(sizing["energy_kJ"]))),
    ]
    out = []
    for title, caption, build in specs:
        notes: list[str] = []
        try:
            fig, _ = build(notes)
        except inputs.MissingInput as e:
            out.append({"title": title, "uri": None, "caption": str(e)})
            continue
        out.append({"title": title, "uri": png_data_uri(fig),
                    "caption": caption + ("" if not notes else " Note: " + "; ".join(notes) + ".")})
    return out


def _energy_grid(energy_kJ: float):
    import numpy as np
    top = max(2.0 * energy_kJ, 2000.0)
    return np.linspace(top / 20, top, 20)


def make_report(energy_kJ: float | None, out_dir: Path, fmt: str = "html", site_path: Path | None = None,
                data_dir: Path | None = None, mass_kg: float | None = None, velocity_m_s: float | None = None,
                shape: str | None = None, impact_height_m: float | None = None,
                announce=None) -> list[Path]:
    """Write report.html and/or report.pdf in `out_dir`; return the paths written. `data_dir`
    None = the repository's data/ or the copy shipped in the package (`inputs.resolve_data_dir`).
    Every input, the output folder and the PDF engine are checked before any work is done."""
    if fmt not in FORMATS:
        raise SpecError(f"format={fmt!r} is not one of {', '.join(FORMATS)}")
    data_dir = inputs.resolve_data_dir(data_dir)
    site = site_for(site_path, energy_kJ, mass_kg, velocity_m_s, shape, impact_height_m)
    try:
        out_dir = check_out_dir(out_dir)
    except ValueError as exc:
        raise SpecError(str(exc)) from None
    if fmt in ("pdf", "both"):
        pdf_engine()
    if announce is not None:   # inputs are good: say what is being made
        announce(data_dir)
    laws, laws_file = load_basis(data_dir)
    sizing = size_for_site(site, data_dir)
    data = ch.ChartData.load(data_dir)

    figures = {"section": png_data_uri(section_figure(sizing))}
    try:
        validation = inputs.load_validation(data_dir)
        figures["parity"] = png_data_uri(ch.validation_parity(data, [])[0])
    except inputs.MissingInput:
        validation = None
    gap = [(p.stem, read_json(p)) for p in inputs.gap_files(data_dir)]
    blind_path = data_dir / "gap" / inputs.BLIND_CHECK
    blind = read_json(blind_path) if blind_path.is_file() else None
    cal_path = data_dir / "calibration" / "calibration.json"
    calibration = read_json(cal_path) if cal_path.is_file() else None
    camp_name = (laws.get("campaign") or {}).get("name")
    camp_files = [p for p in inputs.campaign_files(data_dir) if not camp_name or p.stem == camp_name]
    multi = False
    try:
        table = inputs.campaign_table(data_dir, camp_name or None)
        if "impact_number" in table:
            multi = bool((table["impact_number"].fillna(1) != 1).any())
    except inputs.MissingInput:
        pass
    date = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
    ctx = build_context(sizing, site, figures=figures, charts=report_charts(sizing, site, data),
                        validation=validation, gap=gap, calibration=calibration, blind_check=blind,
                        provenance=provenance_rows(__version__, date, laws_file, laws, camp_files, data_dir),
                        date=date, multi_impact_basis=multi, version=__version__)
    html = render_html(ctx)
    written = []
    if fmt in ("html", "both"):
        p = out_dir / "report.html"
        p.write_text(html, encoding="utf-8")
        written.append(p)
    if fmt in ("pdf", "both"):
        written.append(write_pdf(html, out_dir / "report.pdf"))
    return written
