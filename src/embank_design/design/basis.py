"""Where the design basis (`laws.json`) lives, and loading it.

The basis ships inside the package (`embank_design/basis/laws.json`, package-data) so that
`embank-design size` works after a plain `pip install .`; `embank-design fit` writes it there and
to the repository copy `data/laws.json`. Pure Python (json only): on the `size` fast path.
"""

from __future__ import annotations

import json
from pathlib import Path

from embank_design.files import write_text_atomic

LAWS_SCHEMA = "embank-design/laws/1"


class BasisMissing(FileNotFoundError):
    """No design basis: the campaign has not been fitted yet."""


class BasisInsufficient(BasisMissing, LookupError):
    """A design basis exists but holds no law to size with (e.g. every run reached the limit state)."""


def package_basis_path() -> Path:
    """Path of the design basis shipped inside the package [-]."""
    return Path(__file__).resolve().parent.parent / "basis" / "laws.json"


def load_laws(path: str | Path | None = None) -> dict:
    """Read a laws.json (default: the one shipped in the package) and check its schema tag."""
    p = Path(path) if path is not None else package_basis_path()
    if not p.is_file():
        raise BasisMissing(
            f"design basis not found at {p}: run the DEM campaign and then "
            f"`embank-design fit default` (writes data/laws.json and the packaged copy)")
    try:
        laws = json.loads(p.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, ValueError) as exc:
        raise BasisMissing(f"laws={str(p)!r} is not a readable design basis (a laws.json written by "
                           f"`embank-design fit`): {type(exc).__name__}: {str(exc).splitlines()[0][:120]}") from None
    if not isinstance(laws, dict) or laws.get("schema") != LAWS_SCHEMA:
        laws = laws if isinstance(laws, dict) else {}
        raise BasisMissing(f"{p} is not a design basis (schema={laws.get('schema')!r}, expected {LAWS_SCHEMA!r})")
    return laws


def write_laws(laws: dict, paths: list[Path]) -> list[Path]:
    """Write the same laws.json to every path (atomic replace); return the paths written."""
    text = json.dumps(laws, indent=1, sort_keys=False) + "\n"
    return [write_text_atomic(p, text) for p in paths]
