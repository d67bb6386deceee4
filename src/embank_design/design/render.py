"""Rich table of a sizing result (the dict of `sizing.size_embankment`). Presentation only."""

from __future__ import annotations


_CHECK_LABELS = {"height": "height", "uphill_penetration": "penetration",
                 "downhill_displacement_serviceability": "downhill SLS",
                 "downhill_displacement_ultimate": "downhill ULS", "critical_energy": "E_crit"}


def _f(x: float, nd: int = 2) -> str:
    return f"{x:,.{nd}f}"


def render_sizing(result: dict, console=None) -> None:
    from rich import box
    from rich.console import Console
    from rich.panel import Panel
    from rich.table import Table

    con = console or Console()
    r = result
    if r["warnings"]:
        for w in r["warnings"]:
            con.print(Panel(f"[bold]{w}[/bold]", title="WARNING", style="bold red", box=box.HEAVY))

    pf = r["partial_factors"]
    t = Table(title="Design block (UNI 11211-4 partial factors)", box=box.SIMPLE_HEAVY, show_header=True)
    t.add_column("quantity"); t.add_column("value", justify="right"); t.add_column("note")
    t.add_row("characteristic energy E_k", f"{_f(r['energy_kJ'], 0)} kJ", "as given")
    t.add_row("gamma_Dp (survey quality)", _f(pf["gamma_Dp"]), pf["survey"])
    t.add_row("gamma_vol (block volume)", _f(pf["gamma_vol"]), pf["block_precision"])
    t.add_row("gamma_gamma (unit weight)", _f(pf["gamma_unit_weight"]), "")
    t.add_row("gamma_Tr (trajectory)", _f(pf["gamma_Tr"]), pf["trajectory"])
    t.add_row("E_d/E_k = gvol gg (gTr gDp)^2", _f(pf["energy_factor"], 3), "")
    t.add_row("[bold]design energy E_d[/bold]", f"[bold]{_f(r['design_energy_kJ'], 0)} kJ[/bold]", "")
    t.add_row("block mass m_k -> m_d", f"{_f(r['mass_kg'], 0)} -> {_f(r['design_mass_kg'], 0)} kg", "")
    t.add_row("velocity v_k -> v_d", f"{_f(r['velocity_m_s'], 1)} -> {_f(r['design_velocity_m_s'], 1)} m/s", "")
    t.add_row("block shape, size", f"{r['shape']}, {_f(r['block_size_m'])} m",
              f"density {r['block_density_kg_m3']:g} kg/m3")
    t.add_row("gamma_R on E_crit", _f(pf["gamma_R"]), "")
    con.print(t)
    for a in r["assumptions"]:
        con.print(f"  [italic]assumption:[/italic] {a}")
    env = r.get("envelope") or []
    if len(env) > 1:
        t = Table(title="Design blocks checked (the section must hold each)", box=box.SIMPLE_HEAVY)
        for c in ("block", "governing check", "utilisation", "result"):
            t.add_column(c, justify="left" if c in ("block", "governing check") else "right")
        for e in env:
            t.add_row(e["label"], _CHECK_LABELS.get(e["governing_check"], e["governing_check"]),
                      f"{e['max_utilisation']:.2f}", "pass" if e["passed"] else "FAIL")
        con.print(t)
    con.print(f"  governing design block: [bold]{r['governing_block']}[/bold]")

    g = r["geometry"]
    what = "Checked section" if r.get("mode") == "check" else "Recommended section"
    t = Table(title=f"{what} ({'reinforced' if r['reinforced'] else 'unreinforced'})",
              box=box.SIMPLE_HEAVY)
    t.add_column("dimension"); t.add_column("value", justify="right")
    t.add_column("dimension"); t.add_column("value", justify="right")
    t.add_row("height", f"{_f(g['height_m'])} m", "impact height h", f"{_f(g['impact_height_m'])} m")
    t.add_row("crest width", f"{_f(g['crest_width_m'])} m", "thickness at impact sp",
              f"{_f(g['thickness_at_impact_m'])} m")
    t.add_row("base width", f"{_f(g['base_width_m'])} m", "sp/h", _f(g["sp_over_h"]))
    t.add_row("face angles up/down", f"{g['uphill_face_deg']:g}/{g['downhill_face_deg']:g} deg",
              "area", f"{_f(r['area_m2'])} m2/m")
    t.add_row("freeboard", f"{_f(r['freeboard_m'])} m", "", "")
    con.print(t)
    con.print(f"  why this height: {r['height_reason']}")

    p = r["predicted"]
    t = Table(title="Predicted response at E_d (DEM design basis)", box=box.SIMPLE_HEAVY)
    t.add_column("output"); t.add_column("mean", justify="right"); t.add_column("upper 95%", justify="right")
    t.add_row("uphill penetration", f"{_f(p['uphill_penetration_m'])} m", f"{_f(p['uphill_penetration_upper_m'])} m")
    t.add_row("downhill displacement", f"{_f(p['downhill_displacement_m'])} m",
              f"{_f(p['downhill_displacement_upper_m'])} m")
    t.add_row("critical energy E_crit", f"{_f(r['critical_energy_kJ'], 0)} kJ",
              f"lower 95%: {_f(r['critical_energy_lower_kJ'], 0)} kJ")
    con.print(t)
    con.print(f"  E_crit: {r['critical_energy_basis']}")

    t = Table(title="Checks", box=box.SIMPLE_HEAVY)
    for c in ("check", "value", "limit", "utilisation", "result"):
        t.add_column(c, justify="left" if c == "check" else "right")
    for c in r["checks"]:
        nd = 0 if c["unit"] == "kJ" else 2
        mark = "[green]pass[/green]" if c["passed"] else "[bold red]FAIL[/bold red]"
        label = _CHECK_LABELS.get(c["name"], c["name"])
        name = f"[bold]{label} *[/bold]" if c["name"] == r["governing_check"] else label
        if c.get("attention"):
            mark += " [bold yellow](attention)[/bold yellow]"
        t.add_row(name, f"{_f(c['value'], nd)} {c['unit']}", f"{_f(c['limit'], nd)} {c['unit']}",
                  f"{c['utilisation']:.2f}", mark)
        if "lower_95_kJ" in c:
            t.add_row("  E_crit lower 95%", f"{_f(c['value'], 0)} kJ", f"{_f(c['lower_95_kJ'], 0)} kJ",
                      f"{c['value'] / c['lower_95_kJ']:.2f}" if c["lower_95_kJ"] > 0 else "-",
                      "[bold yellow]ATTENTION[/bold yellow]" if c.get("attention") else "[green]ok[/green]")
    con.print(t)
    con.print(f"  * governing check: [bold]{r['governing_check']}[/bold]")
    for a in r.get("attention") or []:
        con.print(f"  [bold yellow]attention:[/bold yellow] {a}")

    ind = r["independent"]
    t = Table(title="Independent penetration estimates (for comparison)", box=box.SIMPLE_HEAVY)
    t.add_column("method"); t.add_column("penetration", justify="right")
    t.add_row("DEM laws, upper 95% bound", f"{_f(p['uphill_penetration_upper_m'])} m")
    t.add_row("Kar (1978), modified NDRC", f"{_f(ind['kar_penetration_m'])} m")
    t.add_row(f"braking distance (P = {_f(ind['impact_force_kN'], 0)} kN, T = {ind['impact_duration_s'] * 1e3:.0f} ms)",
              f"{_f(ind['braking_distance_m'])} m")
    con.print(t)
    con.print(f"  more conservative of the two independent estimates: {ind['more_conservative_independent']}; "
              f"most conservative overall: {ind['most_conservative_overall']}")
    con.print(f"  {ind['note']}")

    if r["alternatives"]:
        t = Table(title="Alternatives", box=box.SIMPLE_HEAVY)
        for c in ("option", "H [m]", "crest [m]", "base [m]", "faces", "sp/h", "area [m2/m]",
                  "governing (util.)", "result"):
            t.add_column(c)
        for a in r["alternatives"]:
            t.add_row(a["label"], _f(a["height_m"]), _f(a["crest_width_m"]), _f(a["base_width_m"]),
                      f"{a['uphill_face_deg']:g}", _f(a["sp_over_h"]), _f(a["area_m2"]),
                      f"{_CHECK_LABELS.get(a['governing_check'], a['governing_check'])} ({a['max_utilisation']:.2f})",
                      ("pass" if a["passed"] else "FAIL")
                      + ("" if a.get("buildable", True) else ", NOT BUILDABLE"))
        con.print(t)
        for a in r["alternatives"]:
            if not a.get("buildable", True):
                con.print(f"  {a['label']}: not buildable: {a['not_buildable_reason']}")
    b = r["basis"]
    con.print(f"  design basis: campaign {b['campaign']!r} ({b['campaign_sha256']}), "
              f"family {b['family']}, embank-design {b['package_version']}")
