"""Rounding for the report: the only place numbers become text, so the template prints strings.

Precision follows what the design basis can support: lengths to the centimetre, energies to the
kilojoule, angles to the degree, factors to two decimals, utilisations to the percent.
"""

from __future__ import annotations

import math
import re

DASH = "–"


def _bad(x) -> bool:
    return x is None or (isinstance(x, float) and math.isnan(x))


def m(x, unit: bool = True) -> str:
    """Length [m], 2 decimals."""
    return DASH if _bad(x) else f"{float(x):.2f}" + (" m" if unit else "")


def kJ(x, unit: bool = True) -> str:
    """Energy [kJ], nearest kJ, thousands separated by a thin space."""
    return DASH if _bad(x) else f"{float(x):,.0f}".replace(",", "\u2009") + (" kJ" if unit else "")


def kg(x) -> str:
    """Mass [kg] with its value in tonnes."""
    return DASH if _bad(x) else f"{float(x):,.0f}".replace(",", "\u2009") + f" kg ({float(x) / 1000:.1f} t)"


def m_s(x) -> str:
    return DASH if _bad(x) else f"{float(x):.1f} m/s"


def deg(x) -> str:
    return DASH if _bad(x) else f"{float(x):.0f}°"


def ratio(x, digits: int = 2) -> str:
    return DASH if _bad(x) else f"{float(x):.{digits}f}"


def pct(x) -> str:
    """A fraction as a percentage, nearest percent."""
    return DASH if _bad(x) else f"{100 * float(x):.0f} %"


def number(x, unit: str = "") -> str:
    """A value of unknown kind: 3 significant digits, with its unit if given."""
    if _bad(x):
        return DASH
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, (int, float)):
        v = float(x)
        txt = f"{v:,.0f}".replace(",", "\u2009") if abs(v) >= 1000 else f"{v:.3g}"
        return txt + (f" {unit}" if unit else "")
    return str(x)


def by_unit(x, name: str) -> str:
    """Format `x` by the unit suffix of its key (`_m`, `_kJ`, `_kg`, `_deg`, `_m_s`)."""
    for suffix, f in (("_m_s", m_s), ("_kJ", kJ), ("_kg", kg), ("_deg", deg), ("_m", m)):
        if name.endswith(suffix):
            return f(x)
    return number(x)


PAPER = "Oggeri, Vinai & Ronco (2021)"
_PLAIN = (   # internal references and Python literals that reach the report through data files
    (re.compile(r"\s*\((?:see )?DESIGN §[\d.]+\)"), ""),
    (re.compile(r"DESIGN §[\d.]+"), "the design notes"),
    (re.compile(r"\bseed (Fig\.|Table)"), PAPER + r", \1"),
    (re.compile(r"\bthe seed paper\b"), PAPER),
    (re.compile(r"\bseed §\d+"), PAPER),
    (re.compile(r"\bthe seed's\b"), PAPER + "'s"),
    (re.compile(r"\b(\w+) True\b"), r"\1: yes"),
    (re.compile(r"\b(\w+) False\b"), r"\1: no"),
)


def plain(text: str) -> str:
    """`text` in a stakeholder's words: no internal section numbers, the paper cited by author
    and year, flags as yes/no instead of Python's True/False."""
    for pattern, repl in _PLAIN:
        text = pattern.sub(repl, text)
    return text


def plain_all(obj):
    """`plain` applied to every string of a nested context (data URIs left alone)."""
    if isinstance(obj, str):
        return obj if obj.startswith("data:") else plain(obj)
    if isinstance(obj, dict):
        return {k: plain_all(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return type(obj)(plain_all(v) for v in obj)
    return obj
