"""The diagnosis on synthetic surrogate-generated observations: finds a planted effect, says
'none' without one, keeps the DESIGN §12 keys, and never imports the blind check's truth."""

import ast
import subprocess
import sys
from pathlib import Path

import pytest

from embank_design.gap.diagnose import diagnose
from embank_design.gap.observations import normalise
from embank_design.gap.surrogate import fit_surrogate
from tests.unit import gap_synthetic as syn


@pytest.fixture(scope="module")
def sur():
    return fit_surrogate(syn.campaign_table(), "synthetic")


def test_planted_effect_is_identified_with_its_strength(sur):
    obs = normalise(syn.observations({"interface_friction": 0.6}))
    r = diagnose(obs, sur)
    assert r["best_effect"] == "interface_friction"
    top = r["effects"][0]
    # 10 % scatter, 20 tests: over observation seeds 0–11 the strength found is 0.567 ± 0.047
    # (0.48–0.64); seed 1 gives 0.557. 0.1 is ~2 sd of that scatter
    assert top["strength"] == pytest.approx(0.6, abs=0.1)
    assert r["shrink"]["ratio"] < 0.6                        # held-out gap shrinks by > 40 %


def test_no_effect_gives_none(sur):
    r = diagnose(normalise(syn.observations({}, seed=3)), sur)
    assert r["best_effect"] is None and r["verdict"] == "none"


def test_json_keys(sur):
    r = diagnose(normalise(syn.observations({"prior_damage": 0.5})), sur)
    assert {"where", "effects", "best_effect", "ambiguous", "shrink"} <= set(r)
    assert {"before", "after", "ratio", "interval"} <= set(r["shrink"])
    for e in r["effects"]:
        assert {"name", "strength", "score", "heldout_error_before", "heldout_error_after"} <= set(e)
    assert isinstance(r["where"], list) and r["where"]
    assert any(f.get("regime") == "energy" for f in r["where"])


def test_outside_the_surrogate_range_is_not_scored(sur):
    obs = syn.observations({})
    obs["energy_kJ"] = "90000"
    obs["velocity_m_s"] = ""
    r = diagnose(normalise(obs), sur)
    assert r["verdict"] == "out_of_range" and r["best_effect"] is None


def test_diagnose_does_not_import_truth():
    src = Path(__file__).parents[2] / "src" / "embank_design" / "gap"
    for name in ("diagnose.py", "where.py", "surrogate.py", "observations.py", "effects.py", "resim.py",
                 "paired.py", "paired_diagnose.py", "where_paired.py"):
        tree = ast.parse((src / name).read_text())
        mods = [n.module for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)]
        mods += [a.name for n in ast.walk(tree) if isinstance(n, ast.Import) for a in n.names]
        assert not any(m and "truth" in m for m in mods), name
    code = ("import sys, embank_design.gap.diagnose, embank_design.gap.paired_diagnose; "
            "print('embank_design.gap.truth' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
