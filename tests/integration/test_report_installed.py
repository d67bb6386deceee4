"""Issue 25 items 5, 6 and 11: the report reads its design basis from the package, not from the
current directory, so a non-editable install run outside the repository gives the same report;
inputs, the output folder and the PDF engine are checked before the work (exit 2, one line)."""

from __future__ import annotations

import builtins
import os
import re
import subprocess
import sys
from pathlib import Path

import pytest
from typer.testing import CliRunner

from embank_design.cli import app

REPO = Path(__file__).resolve().parents[2]
runner = CliRunner()


def sections(html: str) -> list[str]:
    """The report's section headings and how many charts and tables it holds."""
    heads = re.findall(r"<h[12][^>]*>([^<]*)", html)
    return heads + [f"charts {html.count('data:image/png;base64,')}", f"tables {html.count('<table')}",
                    f"not available {html.count('not available')}"]


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    """`pip install .` (not editable) into a folder of its own, as a user's site-packages."""
    root = tmp_path_factory.mktemp("user")
    target = root / "site" / "packages"   # parents[3] of its campaign/paths.py holds no data/
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "-q", "--no-deps", "--target",
                           str(target), str(REPO)], capture_output=True, text=True, timeout=600)
    if proc.returncode != 0:
        pytest.skip(f"pip cannot build the package here: {proc.stderr.strip().splitlines()[-1:]}")
    return root, target


@pytest.fixture(scope="module")
def repo_report(tmp_path_factory) -> str:
    """The README's report at 3000 kJ, run in the repository (HTML)."""
    out = tmp_path_factory.mktemp("repo_report")
    res = runner.invoke(app, ["report", "--energy", "3000", "--format", "html", "--out", str(out)])
    assert res.exit_code == 0, res.output
    return (out / "report.html").read_text()


def visible_text(html: str) -> str:
    import html as h

    t = re.sub(r"<style.*?</style>", "", html, flags=re.S)
    t = re.sub(r"data:image/png;base64,[A-Za-z0-9+/=]+", "", t)
    return " ".join(h.unescape(re.sub(r"<[^>]+>", " ", t)).split())


def test_the_report_names_the_governing_block_and_flags_the_critical_energy_bound(repo_report):
    text = visible_text(repo_report)
    assert "Governing design block 4.9 t cubic" in text                     # item 1
    assert "Design energy ≤ lower 95 % bound of E_crit" in text             # item 2
    assert "verdict-attention" in repo_report and "PASSES the computed checks, but needs attention" in text
    assert "Why this height" in text                                          # item 4


def test_the_report_has_no_internal_references_nor_python_literals(repo_report):
    text = visible_text(repo_report)
    assert "§" not in text
    assert not re.search(r"\bseed\b(?!s)", text.replace("packing seed", "")), re.findall(r".{40}\bseed\b.{40}", text)
    assert not re.search(r"\b(True|False|None)\b", text), re.findall(r".{40}\b(?:True|False)\b", text)
    assert "Oggeri, Vinai & Ronco" in text
    assert "What was checked" in text and "What it means for this design" in text


def test_installed_outside_the_repo_gives_the_same_report_sections(installed, repo_report):
    root, target = installed
    assert (target / "embank_design" / "basis" / "data" / "validation" / "latest.json").is_file()
    assert not (target / "embank_design" / "basis" / "data" / "laws.json").is_symlink()
    env = {**os.environ, "PYTHONPATH": str(target)}
    env.pop("EMBANK_DATA_DIR", None)
    cmd = [sys.executable, "-m", "embank_design.cli", "report", "--energy", "3000", "--format", "html"]
    outside = subprocess.run([*cmd, "--out", str(root / "r")], cwd=root, env=env, capture_output=True,
                             text=True, timeout=600)
    assert outside.returncode == 0, outside.stderr
    assert "basis/data" in outside.stdout                 # it says which design basis it read
    in_repo = repo_report
    out_html = (root / "r" / "report.html").read_text()
    assert sections(out_html) == sections(in_repo)
    for needle in ("Validation status", "Sim-to-real gap", "MEANO-2"):
        assert needle in out_html, needle


def one_error_line(res) -> str:
    lines = [ln for ln in res.output.splitlines() if ln.strip()]
    assert res.exit_code == 2 and len(lines) == 1, (res.exit_code, lines)
    return lines[0]


@pytest.mark.parametrize("args, needle", [
    (["--data-dir", "/nonexistent"], "data_dir='/nonexistent'"),
    (["--site", "/bin/ls"], "site='/bin/ls'"),
    (["--site", "BADTOML"], "not a readable TOML site file"),
    (["--out", "/proc/x"], "out='/proc/x'"),
    (["--out", "FILE"], "is an existing file"),
])
def test_bad_report_inputs_exit_2_with_one_line(tmp_path, args, needle):
    (tmp_path / "bad.toml").write_text("[design_block\nenergy_kJ = ")
    (tmp_path / "a_file").write_text("x")
    args = [{"BADTOML": str(tmp_path / "bad.toml"), "FILE": str(tmp_path / "a_file")}.get(a, a) for a in args]
    if "--out" not in args:
        args += ["--out", str(tmp_path / "r")]
    line = one_error_line(runner.invoke(app, ["report", "--energy", "3000", *args]))
    assert needle in line, line


def test_a_missing_pdf_engine_is_one_line_and_exit_2_before_the_work(tmp_path, monkeypatch):
    real_import = builtins.__import__

    def no_weasyprint(name, *a, **k):
        if name == "weasyprint":
            raise OSError("cannot load library 'libpango-1.0-0'")
        return real_import(name, *a, **k)

    monkeypatch.delitem(sys.modules, "weasyprint", raising=False)
    monkeypatch.setattr(builtins, "__import__", no_weasyprint)
    line = one_error_line(runner.invoke(app, ["report", "--energy", "3000", "--format", "both",
                                              "--out", str(tmp_path / "r")]))
    assert "WeasyPrint" in line and "--format html" in line
    assert not (tmp_path / "r" / "report.html").exists()   # refused before writing anything


def test_weasyprint_is_installed_with_the_package():
    import tomllib

    deps = tomllib.loads((REPO / "pyproject.toml").read_text())["project"]["dependencies"]
    assert any(d.startswith("weasyprint") for d in deps)   # the README's `pip install .` can make PDFs
