"""umbra.simulate: the pipeline `umbra simulate` runs (sim::SimulateCapture), from Python."""
import numpy as np
import pytest

umbra = pytest.importorskip("umbra", reason="the umbra Python module is not built (PYTHONPATH=build/python)")

SMALL = dict(grid=(8, 8), wall_size=1.0, bins=128, bin_width_ps=32.0, depth=0.5, scene_size=0.5)


def test_noiseless_simulation_equals_the_cli(tmp_path, run_cli):
    c = umbra.simulate(scene="builtin:T", noiseless=True, photons=1e4, **SMALL)
    assert c.layout == "confocal_grid" and c.H.shape == (128, 8, 8)
    assert c.raw_counts is None  # expected values
    assert c.H.sum() / 64 == pytest.approx(1e4, rel=1e-4)  # photons per scan point (mean)
    out = tmp_path / "t.h5"
    run_cli("simulate", "--scene", "builtin:T", "--grid", "8x8", "--wall-size", 1.0, "--bins", 128,
            "--bin-width-ps", 32, "--depth", 0.5, "--scene-size", 0.5, "--photons", 1e4, "--noiseless",
            "--out", out)
    cli = umbra.read_capture(str(out))
    np.testing.assert_allclose(c.H, cli.H, rtol=1e-5, atol=1e-6 * c.H.max())
    assert c.provenance["command"] == "simulate" and c.provenance["scene"] == "builtin:T"
    assert c.scene_info == cli.scene_info
    assert c.delta_t == cli.delta_t


def test_seeded_noise_is_reproducible_and_counts_photons():
    a = umbra.simulate(scene="builtin:plate", photons=2000.0, seed=7, **SMALL)
    b = umbra.simulate(scene="builtin:plate", photons=2000.0, seed=7, **SMALL)
    d = umbra.simulate(scene="builtin:plate", photons=2000.0, seed=8, **SMALL)
    assert a.raw_counts is not None and a.raw_counts.dtype == np.uint32
    np.testing.assert_array_equal(a.raw_counts, b.raw_counts)
    assert not np.array_equal(a.raw_counts, d.raw_counts)
    assert a.sensor_model is not None  # the standard model the counts were sampled with
    # Signal photons per point as requested (plus dark counts, a few per point); Poisson spread 1/sqrt(N).
    per_point = a.raw_counts.sum() / a.num_measurements
    assert per_point == pytest.approx(2000.0, rel=0.02)


def test_non_confocal_laser_grid_gives_the_exhaustive_layout():
    c = umbra.simulate(scene="builtin:plate", laser_grid=(2, 3), noiseless=True,
                       **{**SMALL, "grid": (4, 5)})
    assert c.layout == "laser_sensor_grids"
    assert c.H.shape == (128, 2, 3, 4, 5)
    assert c.laser_grid_xyz.shape == (2, 3, 3) and c.sensor_grid_xyz.shape == (4, 5, 3)


def test_scene_mesh_is_the_simulated_scene(tmp_path, run_cli):
    mesh = umbra.scene_mesh("builtin:T", depth=0.5, scene_size=0.5)
    v, f = mesh.vertices, mesh.faces
    assert v.shape[1] == 3 and f.shape[1] == 3 and f.max() < len(v)
    assert v[:, 2].mean() == pytest.approx(0.5, abs=0.05)
    run_cli("simulate", "--scene", "builtin:T", "--grid", "4x4", "--bins", 256, "--depth", 0.5, "--scene-size",
            0.5, "--noiseless", "--out", tmp_path / "t.h5", "--scene-out", tmp_path / "t.ply")
    cli = umbra.read_mesh(str(tmp_path / "t.ply"))
    np.testing.assert_allclose(cli.vertices, v)
    np.testing.assert_array_equal(cli.faces, f)
    assert "T" in umbra.builtin_scenes()


@pytest.mark.parametrize("kwargs, message", [
    (dict(bins=0), "bins must be positive"),
    (dict(photons=-1.0), "photons must be positive"),
    (dict(scene="builtin:nope"), "nope"),
    (dict(confocal=False), "confocal=False needs laser_grid"),
    (dict(grid=(0, 4)), "grid"),
    (dict(brdf="chalk"), "brdf 'chalk'"),
    (dict(depth=50.0), "no light reaches the sensor"),
    (dict(sensor={"dead_time_ns": "long"}), "dead_time_ns"),
])
def test_simulate_errors(kwargs, message):
    args = dict(scene="builtin:T", **SMALL)
    args.update(kwargs)
    with pytest.raises(umbra.Error, match=message):
        umbra.simulate(**args)
