"""`embank-design charts`: every design chart of DESIGN §9, regenerated from `data/` alone.

Each builder takes the loaded inputs and returns (figure, numbers) or raises MissingInput; the
driver saves what it can and reports, for every chart, either the files written or the input
that is missing. Builders also take a `mark` so the report can draw "this design" on them.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Callable

import numpy as np
import pandas as pd

from embank_design.config import GeometrySpec
from embank_design.plots import inputs, style
from embank_design.plots.critical import plot_critical_energy
from embank_design.plots.energy import curve_numbers, plot_response_vs_energy
from embank_design.plots.save import save_chart
from embank_design.plots.section import plot_section
from embank_design.plots.sizing_chart import SERIES, plot_sizing_chart
from embank_design.plots.validation import plot_parity

# The Meano worked case (DESIGN §4–5): default geometry, 1.17 m / 5000 kg cubic block at 3.0 m.
MEANO_IMPACT_HEIGHT_M = 3.0
MEANO_BLOCK_SIZE_M = 1.17
SNAPSHOT_NAME = "meano"


@dataclass
class ChartOutcome:
    name: str
    title: str
    paths: list[Path] = field(default_factory=list)
    skipped: str | None = None  # reason (names the missing input)
    notes: list[str] = field(default_factory=list)


@dataclass
class ChartData:
    """The inputs of the charts, loaded once; absent ones hold the MissingInput that explains why."""

    data_dir: Path
    rows: pd.DataFrame | inputs.MissingInput
    laws: dict | inputs.MissingInput

    @classmethod
    def load(cls, data_dir: Path) -> "ChartData":
        try:
            laws = inputs.load_laws(data_dir)
        except inputs.MissingInput as e:
            laws = e
        name = None if isinstance(laws, Exception) else (laws.get("campaign") or {}).get("name")
        try:
            rows = inputs.design_rows(inputs.campaign_table(data_dir, name or None))
        except inputs.MissingInput as e:
            rows = e
        return cls(Path(data_dir), rows, laws)

    def need_rows(self) -> pd.DataFrame:
        if isinstance(self.rows, Exception):
            raise self.rows
        if not len(self.rows):
            raise inputs.MissingInput("campaign tables hold no reinforced first-impact rows")
        return self.rows

    def lines(self, notes: list[str]) -> list[inputs.LawLine]:
        if isinstance(self.laws, Exception):
            notes.append(f"fitted lines not drawn: {self.laws}")
            return []
        return inputs.law_lines(self.laws)


def _most_common(rows: pd.DataFrame, cols: list[str]) -> tuple:
    counts = rows.groupby(cols).size()
    return counts.idxmax() if isinstance(counts.idxmax(), tuple) else (counts.idxmax(),)


def displacement_vs_energy(data: ChartData, notes: list[str], mark: dict | None = None,
                           sp_over_h: float | None = None):
    """Seed Fig. 6: uphill penetration and downhill displacement vs energy, per mass and shape,
    at one impact point (the sp/h given, else the one with most runs)."""
    rows = data.need_rows()
    if sp_over_h is None:
        sph = float(_most_common(rows, ["sp_over_h"])[0])
    else:  # the sp/h of the campaign nearest to the one asked for
        sph = float(rows["sp_over_h"].iloc[(rows["sp_over_h"] - sp_over_h).abs().argmin()])
    at = rows[np.isclose(rows["sp_over_h"], sph, atol=5e-3)]
    lines = [ln for ln in data.lines(notes) if abs(ln.sp_over_h - sph) < 5e-3]
    fig, axes = style.new_figure(aspect=0.45, ncols=2)
    tables = []
    own = design_law(data, mark, notes)
    for ax, out in zip(axes, inputs.OUTPUTS):
        m = None if mark is None else {"energy_kJ": mark["energy_kJ"], "value_m": mark.get(out),
                                       "upper_m": mark.get(out.replace("_m", "_upper_m"))}
        plot_response_vs_energy(ax, at, lines, out, by=("mass_kg", "shape"), mark=m)
        if own is not None:
            e, mean, upper = own[out]
            ax.plot(e, mean, "-", color=style.DESIGN_COLOUR, lw=1.8, label=own["label"])
            ax.plot(e, upper, "--", color=style.DESIGN_COLOUR, lw=1.0, label="  its upper 95 % bound")
            ax.set_ylim(top=max(ax.get_ylim()[1], 1.05 * float(np.nanmax(upper))))
        style.legend_outside(ax)
        tables.append(curve_numbers(at, lines, out, ("mass_kg", "shape")))
        if own is not None:
            tables.append(pd.DataFrame({"kind": "law at this design's block", "output": out,
                                        "mass_kg": mark["mass_kg"], "shape": mark["shape"],
                                        "sp_over_h": mark["sp_over_h"], "energy_kJ": own[out][0],
                                        "value_m": own[out][1], "upper_m": own[out][2]}))
    title = f"Displacement vs impact energy: campaign runs and group laws at sp/h = {sph:.2f}"
    if own is not None:
        title += f"; red: the law at this design's block ({own['label'].split('(')[-1]}"
    fig.suptitle(title, fontsize=9)
    return fig, pd.concat(tables, ignore_index=True).assign(sp_over_h_chart=sph)


def design_law(data: ChartData, mark: dict | None, notes: list[str]) -> dict | None:
    """The pooled laws evaluated at the design's own block and sp/h, over energy, as `size` does:
    {output: (energies [kJ], mean [m], upper 95 % [m]), "label"}; None without a design's block."""
    if mark is None or mark.get("mass_kg") is None or mark.get("sp_over_h") is None \
            or isinstance(data.laws, Exception):
        return None
    from embank_design.design.pooled import predict, variables
    from embank_design.design.table import family_key

    fam = family_key({"shape": mark.get("shape", "cubic"), "reinforced": True})
    models = ((data.laws.get("pooled") or {}).get(fam) or {}).get("models") or {}
    if not all(models.get(o) for o in inputs.OUTPUTS):
        notes.append(f"no pooled law for {fam}: the design's own block is not drawn")
        return None
    e = np.linspace(0.0, 1.3 * float(mark["energy_kJ"]), 40)
    out = {"label": f"law at this design's block ({mark['mass_kg'] / 1e3:.3g} t {mark.get('shape', 'cubic')}, "
                    f"sp/h {mark['sp_over_h']:.2f})"}
    for o in inputs.OUTPUTS:
        p = [predict(models[o], variables(float(x), float(mark["mass_kg"]), float(mark["sp_over_h"]))) for x in e]
        out[o] = (e, np.maximum([q.mean for q in p], 0.0), np.maximum([q.upper for q in p], 0.0))
    return out


def response_vs_sph(data: ChartData, notes: list[str], mark: dict | None = None):
    """Seed Fig. 4 left: penetration and bulging vs energy for several sp/h (one mass and shape)."""
    rows = data.need_rows()
    per = rows.groupby(["mass_kg", "shape"])["sp_over_h"].nunique()
    mass, shape = per.idxmax()
    sel = rows[(rows["mass_kg"] == mass) & (rows["shape"] == shape)]
    if sel["sp_over_h"].nunique() < 2:
        notes.append("only one sp/h in the campaign for this block")
    lines = [ln for ln in data.lines(notes) if ln.mass_kg == mass and ln.shape == shape]
    fig, axes = style.new_figure(aspect=0.45, ncols=2)
    tables = []
    for ax, out in zip(axes, inputs.OUTPUTS):
        m = None if mark is None else {"energy_kJ": mark["energy_kJ"], "value_m": mark.get(out),
                                       "upper_m": mark.get(out.replace("_m", "_upper_m"))}
        plot_response_vs_energy(ax, sel, lines, out, by=("sp_over_h",), mark=m)
        tables.append(curve_numbers(sel, lines, out, ("sp_over_h",)).assign(mass_kg=mass, shape=shape))
    fig.suptitle(f"Penetration and bulging vs energy for several sp/h ({shape} block, {mass / 1000:g} t)",
                 fontsize=10)
    return fig, pd.concat(tables, ignore_index=True)


def critical_vs_sph(data: ChartData, notes: list[str], mark: dict | None = None):
    """Seed Fig. 4 right: critical energy vs sp/h (fitted, with the campaign's collapse brackets)."""
    if isinstance(data.laws, Exception):
        notes.append(f"critical energies from the campaign flags only: {data.laws}")
        crit = pd.DataFrame(columns=["mass_kg", "shape", "sp_over_h", "critical_energy_kJ"])
        brackets = inputs.collapse_brackets(data.rows) if not isinstance(data.rows, Exception) else None
    else:
        crit = inputs.critical_energies(data.laws)
        brackets = crit
    has_any = brackets is not None and len(brackets) and \
        brackets[["stable_max_kJ", "collapse_min_kJ"]].notna().any(axis=1).any()
    if not has_any:
        raise inputs.MissingInput("no critical-energy bracket in laws.json nor in the campaign flags")
    fig, (ax,) = style.new_figure(aspect=0.6)
    plot_critical_energy(ax, crit, brackets, mark=mark)
    ax.set_title("Critical impact energy vs sp/h")
    return fig, (brackets if brackets is not None else crit)


def sizing_table(size_fn: Callable[[float], dict], energies_kJ) -> pd.DataFrame:
    """Required geometry per design energy from a sizing function (energy [kJ] -> §12 dict)."""
    rows = []
    for e in energies_kJ:
        try:
            res = size_fn(float(e))
        except (ValueError, LookupError) as err:  # no passing geometry / outside the basis
            rows.append({"energy_kJ": float(e), "design_energy_kJ": np.nan, "note": str(err)})
            continue
        geo = res["geometry"]
        rows.append({"energy_kJ": res["energy_kJ"], "design_energy_kJ": res["design_energy_kJ"],
                     **{col: geo.get(col) for col, _, _ in SERIES},
                     "sp_over_h": geo.get("sp_over_h"), "impact_height_m": geo.get("impact_height_m"),
                     "extrapolation": bool(res.get("extrapolation")), "note": ""})
    return pd.DataFrame(rows)


def sizing(data: ChartData, notes: list[str], mark: dict | None = None,
           size_fn: Callable[[float], dict] | None = None, energies_kJ=None):
    """Required geometry vs design energy, from the sizing rules run over a range of energies."""
    if size_fn is None:
        from embank_design.plots.sizing_source import sizing_function
        size_fn = sizing_function(data.data_dir)
    if energies_kJ is None:
        energies_kJ = np.arange(250.0, 10001.0, 250.0)
    table = sizing_table(size_fn, energies_kJ)
    ok = table.dropna(subset=["design_energy_kJ"])
    if not len(ok):
        raise inputs.MissingInput("the sizing rules found no passing geometry at any energy")
    if len(ok) < len(table):
        notes.append(f"{len(table) - len(ok)} energies without a passing geometry left as gaps")
    fig, (ax,) = style.new_figure(aspect=0.6)
    plot_sizing_chart(ax, table, mark=mark)
    ok = ok.sort_values("design_energy_kJ")
    flags = ok["extrapolation"].fillna(False).astype(bool).to_numpy()
    if flags.any():
        # shade each extrapolated point out to halfway to its neighbours (runs, not min..max)
        e = ok["design_energy_kJ"].to_numpy(float)
        mid = np.r_[e[0], 0.5 * (e[1:] + e[:-1]), e[-1]]
        for k in np.nonzero(flags)[0]:
            ax.axvspan(mid[k], mid[k + 1], color="#F3E0E0", zorder=0,
                       label="extrapolation" if k == np.nonzero(flags)[0][0] else None)
        ax.legend(loc="upper left")
    ax.set_title("Sizing chart: required geometry vs design energy")
    return fig, table


def validation_parity(data: ChartData, notes: list[str], mark: dict | None = None):
    """Simulated vs reference (full-scale test and peer code) with 1:1 and ±25 %."""
    pairs = inputs.validation_pairs(inputs.load_validation(data.data_dir))
    if not len(pairs):
        raise inputs.MissingInput(f"{inputs.validation_path(data.data_dir)} holds no simulated/reference pairs")
    fig, (ax,) = style.new_figure(width_in=style.HALF_WIDTH_IN * 1.3, aspect=1.0)
    plot_parity(ax, pairs)
    ax.set_title("Validation: simulated vs reference")
    return fig, pairs


def section(data: ChartData, notes: list[str], mark: dict | None = None,
            geometry: GeometrySpec | None = None, snapshot_path: Path | None = None):
    """The Meano cross-section to scale, with the simulated deformed state when a snapshot exists."""
    g = geometry or GeometrySpec()
    path = snapshot_path or data.data_dir / "snapshots" / f"{SNAPSHOT_NAME}.npz"
    try:
        snap = inputs.load_snapshot(path)
    except inputs.MissingInput as e:
        snap = None
        notes.append(f"deformed overlay skipped: {e}")
    fig, (ax,) = style.new_figure(aspect=0.62)
    plot_section(ax, g, MEANO_IMPACT_HEIGHT_M, MEANO_BLOCK_SIZE_M, "cubic", snapshot=snap)
    state = "simulated state after the impact" if snap is not None else "as built (no simulated snapshot yet)"
    ax.set_title(f"Meano cross-section to scale, {state}")
    ax.legend(loc="upper left", fontsize=7)
    numbers = {"geometry": {"height_m": g.height_m, "base_width_m": g.base_width_m,
                            "crest_width_m": g.crest_width_m, "uphill_face_deg": g.uphill_face_deg,
                            "downhill_face_deg": g.downhill_face_deg, "n_layers": g.n_layers},
               "impact_height_m": MEANO_IMPACT_HEIGHT_M, "block_size_m": MEANO_BLOCK_SIZE_M,
               "snapshot": str(path) if snap is not None else None}
    if snap is not None:
        d = np.hypot(snap["x1"] - snap["x0"], snap["y1"] - snap["y0"])
        numbers.update(n_disks=int(len(d)), max_displacement_m=float(d.max()))
    return fig, numbers


CHARTS = (
    ("displacement_vs_energy", "Displacement vs energy per mass and shape (as Oggeri, Vinai & Ronco 2021, Fig. 6)", displacement_vs_energy),
    ("response_vs_energy_by_sph", "Penetration and bulging vs energy for several sp/h (as Oggeri et al. 2021, Fig. 4 left)", response_vs_sph),
    ("critical_energy_vs_sph", "Critical energy vs sp/h (as Oggeri et al. 2021, Fig. 4 right)", critical_vs_sph),
    ("sizing_chart", "Sizing chart: required geometry vs design energy", sizing),
    ("validation_parity", "Validation parity plot", validation_parity),
    ("section_meano", "Cross-section with simulated deformed state", section),
)


def make_charts(data_dir: Path, out_dir: Path, only: tuple[str, ...] | None = None,
                builders: dict[str, Callable] | None = None) -> list[ChartOutcome]:
    """Build and save every chart whose inputs exist; return one outcome per chart."""
    data = ChartData.load(Path(data_dir))
    outcomes = []
    for name, title, build in CHARTS:
        if only and name not in only:
            continue
        build = (builders or {}).get(name, build)
        oc = ChartOutcome(name, title)
        try:
            fig, numbers = build(data, oc.notes)
        except inputs.MissingInput as e:
            oc.skipped = str(e)
        else:
            oc.paths = save_chart(fig, numbers, out_dir, name)
        outcomes.append(oc)
    return outcomes
