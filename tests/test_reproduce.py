"""``electrovesicle reproduce``: targets, comparison tables, CLI (issue "Electric field coupling and reproduction")."""

from __future__ import annotations

import json

import pytest

from electrovesicle.cli import main
from electrovesicle.studies.comparison import ramp_table, run_table
from electrovesicle.studies.reproduce import reproduce, target_names
from electrovesicle.studies.targets import EV, TARGETS

ISSUE_TARGETS = ["fig3", "fig4", "fig5", "fig6", "fig8", "fig9", "fig10", "fig12", "mesh-study", "all"]


def test_every_target_of_the_issue_exists():
    assert target_names() == ISSUE_TARGETS
    for target in TARGETS.values():
        assert target.kind in ("run", "ramp")
        if target.kind == "ramp":
            assert len(target.levels) == len(target.level_classes) >= 2


def test_run_table_gives_ours_paper_and_ratio():
    summary = {"bending_energy_J": 82.5 * EV, "shape_class": "sphere", "status": "equilibrium"}
    summary["_history0"] = {"bending_energy_J": 108.0 * EV}
    table = run_table(TARGETS["fig3"], [summary])
    assert "| F_bm final (eV) | 82.5 | 165 | 0.5 |" in table
    assert "| F_bm at t = 0 (eV) | 108 | 216 | 0.5 |" in table
    assert "| Case I | sphere | sphere | yes |" in table


def test_ramp_table_counts_matching_classes():
    target = TARGETS["fig9"]
    summaries = [{"shape_class": c} for c in ("sphere", "prolate", "prolate", "cylinder", "prolate")]
    table = ramp_table(target, list(target.levels), summaries, list(target.level_classes))
    assert "| 20 | prolate | prolate | yes |" in table and "| 50 | prolate | cylinder | no |" in table
    assert "Shape classes matching the paper: 1 of 2 stated levels." in table


def test_bad_target_is_one_line_exit_2(tmp_path, capsys):
    assert main(["reproduce", "fig99", "--out", str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "fig99" in err[0] and "fig3" in err[0]
    assert not (tmp_path / "x").exists()


def test_quick_target_end_to_end_and_resume_skips_it(tmp_path):
    out = tmp_path / "rep"
    assert main(["reproduce", "fig3", "--quick", "--out", str(out), "--no-progress"]) == 0
    table = (out / "fig3" / "comparison.md").read_text()
    assert "F_bm final" in table and "Wall time:" in table
    assert (out / "fig3" / "fig3.png").stat().st_size > 1000
    stamp = (out / "fig3" / "runs" / "Case_I" / "summary.json").stat().st_mtime_ns
    results = reproduce("fig3", out, quick=True, resume=True)
    assert (out / "fig3" / "runs" / "Case_I" / "summary.json").stat().st_mtime_ns == stamp
    assert results[0].table == table
    assert main(["reproduce", "fig3", "--quick", "--out", str(out), "--no-progress"]) == 2  # non-empty, refused


def test_resumed_target_reports_the_runs_wall_time_over_every_invocation(tmp_path):
    out = tmp_path / "rep"
    reproduce("fig3", out, quick=True)
    path = out / "fig3" / "runs" / "Case_I" / "summary.json"
    summary = json.loads(path.read_text())
    summary["wall_time_s"] = 5000.0  # as if the run had taken long in an earlier invocation
    path.write_text(json.dumps(summary))
    (out / "fig3" / "comparison.md").unlink()  # as if interrupted after the run, before the table
    first = reproduce("fig3", out, quick=True, resume=True)[0]
    assert float(first.table.split("Wall time: ")[1].split()[0]) < 5000.0  # the finished run is loaded, not rerun
    assert "over every invocation is 5000 s." in first.table and first.wall_time_s == 5000.0
    again = reproduce("fig3", out, quick=True, resume=True)[0]  # skipped: its table is read back
    assert again.wall_time_s == 5000.0


@pytest.mark.slow
@pytest.mark.parametrize("name", [n for n in ISSUE_TARGETS if n not in ("all", "fig3")])
def test_every_quick_target_runs_end_to_end(tmp_path, name):
    out = tmp_path / "rep"
    assert main(["reproduce", name, "--quick", "--out", str(out), "--no-progress"]) == 0
    assert (out / name / "comparison.md").is_file() and (out / name / f"{name}.png").is_file()


@pytest.mark.slow
def test_quick_ramp_target_in_maxwell_mode(tmp_path):
    """At 70 kV/m the Maxwell traction breaks the coarse diffuse interface (validation.md §11): the level fails,
    and the command must say so (exit 3, FAILED in the table) after writing every other output."""
    out = tmp_path / "rep"
    code = main(["reproduce", "fig6", "--quick", "--model", "maxwell", "--out", str(out), "--no-progress"])
    table = (out / "fig6" / "comparison.md").read_text()
    assert "field.model = maxwell" in table
    assert code == 3 and "FAILED" in table
    assert (out / "fig6" / "fig6.png").is_file()
    config = (out / "fig6" / "ramp" / "01_E0_70000" / "config.toml").read_text()
    assert 'model = "maxwell"' in config
