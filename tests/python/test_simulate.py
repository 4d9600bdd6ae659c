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
    # Work bounds as the CLI's (issue 18): refused before anything is allocated.
    (dict(grid=(1024, 1024), confocal=False, laser_grid=(1024, 1024)), "histogram values"),
    (dict(bounces=4, samples=2**31 - 1), "subpaths"),
])
def test_simulate_errors(kwargs, message):
    args = dict(scene="builtin:T", **SMALL)
    args.update(kwargs)
    with pytest.raises(umbra.Error, match=message):
        umbra.simulate(**args)


def test_sensor_model_file_and_its_errors_match_the_cli(tmp_path, run_cli):
    good = tmp_path / "sensor.json"
    good.write_text('{"dark_count_rate_hz": 0.0, "irf": {"model": "gaussian", "sigma_ps": 40.0}}')
    c = umbra.simulate(scene="builtin:T", sensor=str(good), photons=1e3, seed=2, **SMALL)
    assert c.sensor_model["irf"]["sigma_ps"] == 40.0
    assert c.provenance["sensor_model_file"] == str(good)
    bad = tmp_path / "gains.json"
    bad.write_text('{"gain": [1.0, 2.0]}')
    with pytest.raises(umbra.Error) as e:
        umbra.simulate(scene="builtin:T", sensor=str(bad), **SMALL)
    assert str(e.value) == f"{bad}: 2 gains for 64 measurements"
    cli = run_cli("simulate", "--scene", "builtin:T", "--grid", "8x8", "--bins", 128, "--sensor", bad,
                  "--out", tmp_path / "x.h5", check=False)
    assert cli.returncode == 1 and cli.stderr.strip() == f"umbra simulate: {e.value}"
    assert not (tmp_path / "x.h5").exists()


def test_a_mesh_file_scene_renders_as_the_builtin_it_came_from(tmp_path):
    umbra.scene_mesh("builtin:T", depth=0.5, scene_size=0.5).write(str(tmp_path / "t.ply"))
    from_file = umbra.simulate(scene=str(tmp_path / "t.ply"), noiseless=True, **SMALL)
    builtin = umbra.simulate(scene="builtin:T", noiseless=True, **SMALL)
    np.testing.assert_allclose(from_file.H, builtin.H, rtol=1e-4, atol=1e-6 * builtin.H.max())
