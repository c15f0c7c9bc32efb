"""``electrovesicle frequency-scan`` (issue 6): argument parsing, CSV and figure of a tiny scan."""

from __future__ import annotations

import csv
import math

import pytest
from conftest import TINY

from electrovesicle.cli import main
from electrovesicle.model.parameters import ConfigError
from electrovesicle.studies.frequency_scan import parse_frequencies


def test_parse_frequencies_linear_and_log():
    assert parse_frequencies("0:2e6:3", False) == [0.0, 1e6, 2e6]
    values = parse_frequencies("1e4:1e6:3", True)
    assert values == pytest.approx([1e4, 1e5, 1e6], rel=1e-12)
    for bad, log in (("1e4:1e3:3", False), ("0:1e6:3", True), ("1:2", False), ("1:2:0", False), ("a:b:c", False)):
        with pytest.raises(ConfigError, match="--f"):
            parse_frequencies(bad, log)


def test_cli_rejects_bad_scan_arguments(capsys):
    assert main(["frequency-scan", "cell", "--f", "1e6:1e3:3", "--E0", "100"]) == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("electrovesicle: error: --f") and "\n" not in err


def test_tiny_scan_writes_csv_and_figure(tmp_path):
    out = tmp_path / "scan"
    args = ["frequency-scan", "cell-case1", "--f", "1e4:1e6:2", "--log", "--E0", "2000", "--out", str(out)]
    for override in [*TINY, "time.t_end=3.0"]:
        args += ["--set", override]
    assert main(args) == 0
    with open(out / "frequency_scan.csv") as handle:
        rows = list(csv.DictReader(handle))
    assert [float(row["frequency_Hz"]) for row in rows] == pytest.approx([1e4, 1e6])
    assert all(math.isfinite(float(row["aspect_ratio"])) for row in rows)
    # sharp theory: prolate-pulling P2 traction at 10 kHz, oblate-pulling at 1 MHz (sigma_i < sigma_o)
    assert float(rows[0]["sharp_traction_P2_Pa"]) > 0 > float(rows[1]["sharp_traction_P2_Pa"])
    assert (out / "frequency_scan.png").stat().st_size > 1000
