"""Print the validation report as tables (rich): both slice models side by side."""

from __future__ import annotations


def _mark(ok: bool) -> str:
    return "[green]pass[/green]" if ok else "[red]FAIL[/red]"


def print_validation(rep: dict, console) -> None:
    from rich.table import Table

    reports = rep.get("slice_models") or {rep.get("slice_model", "?"): rep}
    models = list(reports)
    t = Table(title=f"Table 2 of the seed: ours vs PFC2D ({rep['resolution']} resolution)")
    t.add_column("case")
    t.add_column("block")
    for q in ("pen.", "down."):
        t.add_column(f"{q} PFC2D")
        for m in models:
            t.add_column(f"{q} {m}")
    for n, r in enumerate(rep["table2"]):
        cells = [r["test_id"], f"{r['shape']} {r['mass_kg'] / 1e3:g} t {r['energy_kJ']:g} kJ"]
        for q in ("uphill_penetration_m", "downhill_displacement_m"):
            cells.append(f"{r[f'{q}_pfc2d']:.2f}")
            for m in models:
                rr = reports[m]["table2"][n]
                cells.append(f"{rr[f'{q}_ours']:.2f} ({rr[f'{q}_rel_error']:+.0%})")
        t.add_row(*cells)
    console.print(t)
    for title, key in (("Full-scale outcomes (Meano)", "outcomes"), ("Findings of the seed", "findings"),
                       ("Plausibility", "plausibility")):
        t = Table(title=title)
        t.add_column("check")
        for m in models:
            t.add_column(f"slice {m}")
        for n, f in enumerate(rep[key]):
            t.add_row(f["name"], *[f"{_mark(reports[m][key][n]['passed'])} {reports[m][key][n]['numbers']}"
                                   for m in models])
        console.print(t)
    for m in models:
        console.print(reports[m]["summary"])
    if "default_slice_model" in rep:
        console.print(f"default slice model: {rep['default_slice_model']} — {rep['default_reason']}")
