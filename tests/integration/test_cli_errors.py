"""Issue 25 items 11 and 12: output paths and unreadable inputs are refused before any work
(exit 2, one line), and a first `simulate` says what its minutes are spent on."""

from __future__ import annotations

import pytest
from typer.testing import CliRunner

from embank_design.cli import app, first_run_notes

runner = CliRunner()


def one_error_line(res) -> str:
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1, (res.exit_code, lines)
    return lines[0]


@pytest.mark.timeout(60)   # before issue 25 it ran the whole impact (26 s at campaign resolution), then failed
@pytest.mark.parametrize("out", ["/proc/x", "FILE"])
def test_simulate_checks_its_output_folder_before_running(tmp_path, out):
    if out == "FILE":
        out = str(tmp_path / "f")
        (tmp_path / "f").write_text("x")
    line = one_error_line(runner.invoke(app, ["simulate", "--mass", "5000", "--velocity", "31",
                                              "--resolution", "tiny", "--out", out]))
    assert f"out={out!r}" in line


@pytest.mark.parametrize("content", [None, b"[grid\nenergies = "])
def test_campaign_run_of_an_unreadable_spec_exits_2(tmp_path, content):
    path = "/bin/ls" if content is None else str(tmp_path / "bad.toml")
    if content is not None:
        (tmp_path / "bad.toml").write_bytes(content)
    line = one_error_line(runner.invoke(app, ["campaign", "run", path, "--data-dir", str(tmp_path)]))
    assert path in line


def test_a_first_simulate_says_it_compiles_and_builds_once(tmp_path, monkeypatch):
    from embank_design.embankment.materials import default_set

    monkeypatch.setenv("EMBANK_NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    monkeypatch.setenv("EMBANK_CACHE_DIR", str(tmp_path / "builds"))
    from embank_design.cli import build_case

    case = build_case(5000.0, 31.0, None, "cubic", 3.0, 4.2, 5.0, 67.0, False, "tiny", None, 0, 5.0)
    notes = first_run_notes(case, default_set()[0])
    assert len(notes) == 2
    assert "compiling the solver kernels" in notes[0] and "once" in notes[0]
    assert "building this embankment" in notes[1] and "cached in" in notes[1]
    (tmp_path / "builds").mkdir(exist_ok=True)
    kdir = next((tmp_path / "numba").iterdir())
    (kdir / "x.nbi").write_text("")
    assert len(first_run_notes(case, default_set()[0])) == 1   # kernels cached: only the build is said
