"""The rrs command: a short real run end to end, JSON layout, figures, and bad arguments."""

import json

import pytest

from rhc.studies.cli import main
from rhc.studies.runner import RECORD_FIELDS


def test_rrs_run_writes_table_json_and_figures(tmp_path, capsys):
    out, js = tmp_path / "figs", tmp_path / "runs.json"
    code = main(["run", "--scenario", "A", "--controllers", "rhc,notch", "--realisations", "2", "--duration", "30",
                 "--identification", "100", "--workers", "1", "--json", str(js), "--out", str(out)])
    assert code == 0
    text = capsys.readouterr().out
    assert "roll RMS [deg]" in text and "rhc" in text and "notch" in text
    data = json.loads(js.read_text())
    assert data["scenario"] == "A"
    assert {r["controller"] for r in data["runs"]} == {"open", "rhc", "notch"}
    assert len(data["runs"]) == 6
    for r in data["runs"]:
        assert set(RECORD_FIELDS) <= set(r)
    assert data["summary"]["rhc"]["bound_violations"] == 0
    assert (out / "timeseries_rhc.png").stat().st_size > 10_000
    assert (out / "reductions.png").exists()


@pytest.mark.parametrize("argv", [
    ["run", "--scenario", "Z"],
    ["run", "--controllers", "rhc,lqg"],
    ["run", "--horizon", "0"],
    ["run", "--duration", "0.3"],
    ["run", "--realisations", "x"],
    ["horizon-study", "--horizons", "0,1"],
    ["frobnicate"],
])
def test_bad_arguments_give_one_line_and_exit_2(argv, capsys):
    try:
        code = main(argv)
    except SystemExit as exc:
        code = exc.code
    assert code == 2
    err = capsys.readouterr().err.strip()
    assert err.startswith("rrs: error:") and "\n" not in err
