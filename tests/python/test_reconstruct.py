"""umbra.reconstruct / Reconstruction / evaluate: the same volume and metrics as the CLI, the (X, Y, Z)
layout, errors as umbra.Error, and the GIL released while reconstructing."""
import json
import sys
import threading
import time

import numpy as np
import pytest

umbra = pytest.importorskip("umbra", reason="the umbra Python module is not built (PYTHONPATH=build/python)")

SIM = dict(grid=(16, 16), wall_size=1.0, bins=256, bin_width_ps=16.0, depth=0.5, scene_size=0.5)


@pytest.fixture(scope="module")
def capture():
    return umbra.simulate(scene="builtin:T", photons=1e4, seed=1, **SIM)


@pytest.mark.parametrize("method", ["lct", "fbp"])
def test_same_volume_as_the_cli(method, capture, tmp_path, run_cli):
    path = tmp_path / "c.h5"
    capture.write(str(path))
    opts = dict(voxels=24) if method == "fbp" else {}
    r = umbra.reconstruct(capture, method=method, threads=1, **opts)
    args = ["--voxels", 24] if method == "fbp" else []
    run_cli("reconstruct", "--method", method, "--in", path, "--out", tmp_path / "r", "--threads", 1, *args)
    cli = umbra.read_reconstruction(str(tmp_path / "r"))
    np.testing.assert_array_equal(r.volume, cli.volume)
    np.testing.assert_array_equal(r.x, cli.x)
    np.testing.assert_array_equal(r.z, cli.z)
    np.testing.assert_array_equal(r.depth, cli.depth)
    report = json.loads((tmp_path / "r" / "report.json").read_text())
    assert r.report["surface"] == report["surface"]
    assert r.report["parameters"] == report["parameters"]
    assert r.report["method"] == method


def test_volume_depth_and_surface_layout(capture):
    r = umbra.reconstruct(capture, method="lct")
    X, Y, Z = r.volume.shape
    assert r.volume.dtype == np.float32
    assert (len(r.x), len(r.y), len(r.z)) == (X, Y, Z) == (16, 16, len(r.z))
    assert not r.volume.flags.owndata  # a view of the reconstruction
    # depth[ix, iy] is the z of the strongest voxel of column (ix, iy) where there is a surface.
    ix, iy = np.unravel_index(np.argmax(r.volume.max(axis=2)), (X, Y))
    assert np.isfinite(r.depth[ix, iy])
    assert abs(r.depth[ix, iy] - r.z[np.argmax(r.volume[ix, iy])]) <= (r.z[1] - r.z[0])
    # depth_image is the same map as seen from the wall (column 0 at the largest x, row 0 at the largest y).
    np.testing.assert_array_equal(r.depth_image[::-1, ::-1].T, r.depth)
    vertices, faces = r.surface
    assert vertices.shape[1] == 3 and faces.shape[1] == 3 and faces.max() < len(vertices)
    assert r.report["surface"]["mesh_faces"] == len(faces)
    # The T stands 0.5 m from the wall.
    assert np.nanmedian(r.depth) == pytest.approx(0.5, abs=0.05)


def test_evaluate_equals_the_cli(capture, tmp_path, run_cli):
    r = umbra.reconstruct(capture, method="lct")
    truth = umbra.scene_mesh("builtin:T", depth=0.5, scene_size=0.5)
    metrics = umbra.evaluate(r, truth)
    assert 0.5 < metrics["coverage"] <= 1.0
    assert metrics["median_abs_depth_error_m"] < 0.05
    # The same through files and the CLI.
    r.write(str(tmp_path / "r"))
    truth.write(str(tmp_path / "truth.ply"))
    cli = json.loads(run_cli("evaluate", "--recon", tmp_path / "r", "--truth", tmp_path / "truth.ply",
                             "--json").stdout)
    for key in ("coverage", "truth_pixels", "both_pixels", "excess_pixels", "median_abs_depth_error_m"):
        assert metrics[key] == pytest.approx(cli[key]), key
    # A path and (vertices, faces) give the same.
    assert umbra.evaluate(r, str(tmp_path / "truth.ply")) == metrics
    assert umbra.evaluate(r, (truth.vertices, truth.faces)) == metrics


def test_reconstruct_errors(capture, run_cli):
    with pytest.raises(umbra.Error, match=r"unknown method 'nope' \(known: bp, fbp, lct, fk, phasor, synthesis\)"):
        umbra.reconstruct(capture, method="nope")
    with pytest.raises(umbra.Error, match="unknown option 'voxel'"):
        umbra.reconstruct(capture, method="fbp", voxel=8)
    with pytest.raises(umbra.Error, match="option 'voxels': wrong type"):
        umbra.reconstruct(capture, method="fbp", voxels="many")
    with pytest.raises(umbra.Error, match="downsample"):
        umbra.reconstruct(capture, method="lct", downsample=0)
    with pytest.raises(umbra.Error, match="truth_mesh"):
        umbra.evaluate(umbra.reconstruct(capture, method="lct"), 42)
    with pytest.raises(umbra.Error, match="missing"):
        umbra.read_reconstruction("missing")


def test_reconstruct_releases_the_gil(capture):
    # One reconstruction in a worker thread while the main thread runs Python. Were the GIL held for the
    # whole C++ call, the main thread could run only around its entry and exit (within a switch interval,
    # 0.5 ms here), never in the middle half of the call.
    previous = sys.getswitchinterval()
    sys.setswitchinterval(0.0005)
    window = {}

    def work():
        window["start"] = time.perf_counter()
        umbra.reconstruct(capture, method="fbp", voxels=64, threads=1)
        window["end"] = time.perf_counter()

    steps = []
    try:
        worker = threading.Thread(target=work)
        worker.start()
        while worker.is_alive():
            steps.append(time.perf_counter())
        worker.join()
    finally:
        sys.setswitchinterval(previous)
    d = window["end"] - window["start"]
    assert any(window["start"] + 0.25 * d < t < window["end"] - 0.25 * d for t in steps)


def test_synthesis_options_reach_the_method_as_the_cli_flags(tmp_path, run_cli):
    small = umbra.simulate(scene="builtin:plate", grid=(8, 8), bins=128, bin_width_ps=32.0, photons=2e4, seed=3)
    path = tmp_path / "s.h5"
    small.write(str(path))
    r = umbra.reconstruct(small, method="synthesis", sigma0=0.09, eta=0.02, loss="l2", threads=1)
    assert r.report["parameters"]["sigma0_m"] == pytest.approx(0.09)
    assert r.report["parameters"]["eta"] == pytest.approx(0.02)
    run_cli("reconstruct", "--method", "synthesis", "--in", path, "--out", tmp_path / "r", "--threads", 1,
            "--sigma0", 0.09, "--eta", 0.02, "--loss", "l2")
    np.testing.assert_array_equal(r.volume, umbra.read_reconstruction(str(tmp_path / "r")).volume)
    with pytest.raises(umbra.Error, match="options of method='synthesis', not 'lct'"):
        umbra.reconstruct(small, method="lct", sigma0=0.1)
    with pytest.raises(umbra.Error, match="loss 'l1'"):
        umbra.reconstruct(small, method="synthesis", loss="l1")


def test_diagnose_names_a_concealed_background_as_the_cli(tmp_path, run_cli):
    # Rendered with 2 extra counts per bin of background; the file carries a model without it.
    mesh = umbra.scene_mesh("builtin:plate", depth=0.6)
    c = umbra.simulate(scene="builtin:plate", depth=0.6, grid=(4, 4), bins=64, bin_width_ps=64.0,
                       t_start_ps=3000.0, photons=3e4, seed=5,
                       sensor={"background_counts_per_bin": 2.0, "irf": {"model": "gaussian", "sigma_ps": 40.0}})
    c.sensor_model = {"background_counts_per_bin": 0.0, "irf": {"model": "gaussian", "sigma_ps": 40.0}}
    report = umbra.diagnose(c, mesh, max_effects=1, out=str(tmp_path / "d"))
    assert "background" in report["verdict"]
    for e in report["effects"]:
        assert {"name", "params", "deviance_before", "deviance_after", "delta_bic", "accepted"} <= set(e)
    # The CLI on the same capture and mesh says the same.
    c.write(str(tmp_path / "c.h5"))
    mesh.write(str(tmp_path / "plate.ply"))
    run_cli("diagnose", "-q", "--in", tmp_path / "c.h5", "--scene", tmp_path / "plate.ply", "--out",
            tmp_path / "cli", "--max-effects", 1)
    cli = json.loads((tmp_path / "cli" / "report.json").read_text())
    assert cli["verdict"] == report["verdict"]
    assert cli["base"]["deviance"] == pytest.approx(report["base"]["deviance"], rel=1e-9)
    assert (tmp_path / "d" / "report.json").is_file()
    # A reconstruction's surface is a scene too (as --recon DIR): taken, the options are checked next.
    r = umbra.reconstruct(c, method="lct")
    with pytest.raises(umbra.Error, match="point_step|point step") as e:
        umbra.diagnose(c, r, point_step=0)
    assert "scene" not in str(e.value)
    with pytest.raises(umbra.Error, match="scene: expected a mesh file path"):
        umbra.diagnose(c, 42)
