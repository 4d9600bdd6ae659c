"""umbra.calibrate: the fit of `umbra calibrate`, on the real measured jitter histogram."""
import json

import pytest

umbra = pytest.importorskip("umbra", reason="the umbra Python module is not built (PYTHONPATH=build/python)")


def test_irf_fit_equals_the_cli_and_merges_into_cal_json(shared_data, tmp_path, run_cli):
    jitter = shared_data / "irf" / "jitter.mat"
    if not jitter.is_file():
        pytest.skip(f"{jitter} not found")
    part = umbra.calibrate("irf", str(jitter))
    irf = part["sensor_model"]["irf"]
    assert irf["model"] == "emg"
    assert 30 < irf["fwhm_ps"] < 45  # the README's "FWHM about 37 ps with a long tail"
    assert part["uncertainty"] and part["report"]
    cli = json.loads(run_cli("calibrate", "--kind", "irf", "--in", jitter, "--out", tmp_path / "cli.json",
                             "--json").stdout)
    assert cli["sensor_model"] == part["sensor_model"]
    # out= merges the part into a cal.json as the CLI does; its model then reads as a sensor model.
    umbra.calibrate("irf", str(jitter), out=str(tmp_path / "py.json"))
    assert json.loads((tmp_path / "py.json").read_text()) == json.loads((tmp_path / "cli.json").read_text())
    c = umbra.simulate(scene="builtin:T", grid=(4, 4), bins=128, bin_width_ps=32, sensor=str(tmp_path / "py.json"))
    assert c.sensor_model["irf"]["model"] == "emg"


def test_calibrate_errors():
    with pytest.raises(umbra.Error, match="kind"):
        umbra.calibrate("colour", "x.ptu")
    with pytest.raises(umbra.Error, match="irf_model 'box'"):
        umbra.calibrate("irf", "x.mat", irf_model="box")
    with pytest.raises(umbra.Error, match="missing.mat"):
        umbra.calibrate("irf", "missing.mat")
