"""umbra.read_ptu on the real PicoQuant recordings: records, summary and histograms."""
import numpy as np
import pytest

umbra = pytest.importorskip("umbra", reason="the umbra Python module is not built (PYTHONPATH=build/python)")


def ptu_path(shared_data, name):
    path = shared_data / "picoquant" / name
    if not path.is_file():
        pytest.skip(f"{path} not found")
    return str(path)


def test_t3_records_and_histograms(shared_data, run_cli):
    path = ptu_path(shared_data, "hydraharp_v2_t3.ptu")
    p = umbra.read_ptu(path)
    assert p.records.dtype == np.uint32 and len(p.records) == 106349
    assert p.summary["records"] == len(p.records)
    h = p.histograms
    assert h.dtype == np.uint32 and h.shape[0] == 1
    # Every photon (all channels, every dtime at the native resolution) is in the one histogram.
    assert int(h.sum()) == p.summary["photons"]
    np.testing.assert_array_equal(p.capture.raw_counts.reshape(-1), h[0])
    import json
    assert json.loads(run_cli("info", "--json", path).stdout)["records"] == len(p.records)


def test_t2_file(shared_data):
    p = umbra.read_ptu(ptu_path(shared_data, "picoharp300_t2.ptu"))
    assert len(p.records) == 929254 == p.summary["records"]
    assert p.histograms.shape == (1, p.capture.bins)


def test_not_a_ptu_is_an_error(tmp_path):
    bad = tmp_path / "x.ptu"
    bad.write_bytes(b"not a photon stream")
    with pytest.raises(umbra.Error, match="x.ptu"):
        umbra.read_ptu(str(bad))
