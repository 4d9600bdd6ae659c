"""umbra.Capture: numpy arrays in tal's layout, from_arrays -> write -> read_capture round trips of every
layout, zero-copy views, errors as umbra.Error."""
import numpy as np
import pytest

umbra = pytest.importorskip("umbra", reason="the umbra Python module is not built (PYTHONPATH=build/python)")

T = 16


def grid_points(nx, ny, size=1.0, z=0.0):
    x = -size / 2 + (np.arange(nx) + 0.5) * size / nx
    y = -size / 2 + (np.arange(ny) + 0.5) * size / ny
    xx, yy = np.meshgrid(x, y, indexing="ij")
    return np.stack([xx, yy, np.full_like(xx, z)], axis=-1)


def random_h(shape, seed=1):
    return np.random.default_rng(seed).random(shape, dtype=np.float32)


def assert_same_capture(a, b):
    assert a.layout == b.layout
    np.testing.assert_array_equal(a.H, b.H)
    np.testing.assert_array_equal(a.sensor_grid_xyz, b.sensor_grid_xyz)
    np.testing.assert_array_equal(a.laser_grid_xyz, b.laser_grid_xyz)
    np.testing.assert_array_equal(a.sensor_grid_normals, b.sensor_grid_normals)
    np.testing.assert_array_equal(a.laser_xyz, b.laser_xyz)
    assert a.delta_t == b.delta_t
    assert a.t_start == b.t_start
    assert a.t_accounts_first_and_last_bounces == b.t_accounts_first_and_last_bounces
    assert a.sensor_model == b.sensor_model
    assert a.scene_info == b.scene_info
    if a.raw_counts is None:
        assert b.raw_counts is None
    else:
        np.testing.assert_array_equal(a.raw_counts, b.raw_counts)


# (H shape, sensor points, laser points, expected layout)
LAYOUTS = {
    "confocal_grid": ((T, 4, 3), grid_points(4, 3), grid_points(4, 3)),
    "single_laser_grid": ((T, 4, 3), grid_points(4, 3), np.array([[[0.1, 0.2, 0.0]]])),
    "laser_sensor_grids": ((T, 2, 3, 4, 5), grid_points(4, 5), grid_points(2, 3, 0.5)),
    "sensor_list": ((T, 7), grid_points(7, 1).reshape(7, 3), np.array([0.0, 0.1, 0.0])),
    "pair_list": ((T, 6), grid_points(6, 1).reshape(6, 3), grid_points(6, 1, 0.5).reshape(6, 3)),
}


@pytest.mark.parametrize("layout", sorted(LAYOUTS))
def test_from_arrays_write_read_round_trip(layout, tmp_path):
    shape, sensors, lasers = LAYOUTS[layout]
    H = random_h(shape)
    c = umbra.Capture.from_arrays(H=H, sensor_grid_xyz=sensors, laser_grid_xyz=lasers, delta_t=0.0048,
                                  t_start=0.25, t_accounts_first_and_last_bounces=True,
                                  laser_xyz=(0.0, 0.0, -1.0), scene_info="scene: test\n")
    assert c.layout == layout
    assert c.H.shape == shape and c.H.dtype == np.float32
    np.testing.assert_array_equal(c.H, H)
    assert c.delta_t == pytest.approx(0.0048, rel=1e-15)
    assert c.t_start == pytest.approx(0.25, rel=1e-15)
    assert c.raw_counts is None
    assert c.num_measurements == int(np.prod(shape[1:]))
    # The grids come back in tal's shapes.
    assert c.sensor_grid_xyz.shape[-1] == 3
    np.testing.assert_array_equal(c.sensor_grid_xyz.reshape(-1, 3), sensors.reshape(-1, 3))
    np.testing.assert_array_equal(c.laser_grid_xyz.reshape(-1, 3), np.asarray(lasers).reshape(-1, 3))
    path = tmp_path / f"{layout}.h5"
    c.write(str(path))
    back = umbra.read_capture(str(path))
    assert_same_capture(c, back)
    assert umbra.detect_format(str(path)) == "native"


def test_layout_of_histogram_index():
    # H[t, ix, iy] is the histogram of grid point (ix, iy): a histogram put at one point stays there.
    H = np.zeros((T, 4, 3), np.float32)
    H[5, 2, 1] = 7.0
    c = umbra.Capture.from_arrays(H=H, sensor_grid_xyz=grid_points(4, 3), laser_grid_xyz=grid_points(4, 3),
                                  delta_t=0.01)
    assert c.H[5, 2, 1] == 7.0 and c.H.sum() == 7.0
    np.testing.assert_array_equal(c.sensor_grid_xyz[2, 1], grid_points(4, 3)[2, 1])


def test_integer_H_is_raw_counts_and_survives_a_round_trip(tmp_path):
    counts = np.random.default_rng(3).poisson(5.0, (T, 4, 4)).astype(np.uint16)
    c = umbra.Capture.from_arrays(H=counts, sensor_grid_xyz=grid_points(4, 4), laser_grid_xyz=grid_points(4, 4),
                                  delta_t=0.0012)
    assert c.raw_counts.dtype == np.uint32
    np.testing.assert_array_equal(c.raw_counts, counts)
    np.testing.assert_array_equal(c.H, counts.astype(np.float32))
    c.write(str(tmp_path / "counts.h5"))
    back = umbra.read_capture(str(tmp_path / "counts.h5"))
    np.testing.assert_array_equal(back.raw_counts, counts)


def test_H_is_a_writable_view_of_the_capture():
    c = umbra.Capture.from_arrays(H=random_h((T, 3, 3)), sensor_grid_xyz=grid_points(3, 3),
                                  laser_grid_xyz=grid_points(3, 3), delta_t=0.01)
    h = c.H
    assert not h.flags.owndata
    h[0, 1, 2] = 42.0
    assert c.H[0, 1, 2] == 42.0  # the same memory, not a copy
    # Time-first view of measurement-major memory: time is the fastest axis in memory.
    assert h.strides[0] == 4 and h.strides[2] == 4 * T
    del c
    assert h[0, 1, 2] == 42.0  # the view keeps the capture alive


def test_sensor_model_is_a_dict_with_the_design_keys(tmp_path):
    c = umbra.Capture.from_arrays(H=random_h((T, 2, 2)), sensor_grid_xyz=grid_points(2, 2),
                                  laser_grid_xyz=grid_points(2, 2), delta_t=0.01)
    assert c.sensor_model is None
    c.sensor_model = {"dark_count_rate_hz": 100.0, "irf": {"model": "gaussian", "sigma_ps": 30.0}}
    m = c.sensor_model
    for key in ("irf", "dark_count_rate_hz", "background_counts_per_bin", "dead_time_ns",
                "laser_repetition_rate_hz"):
        assert key in m
    assert m["dark_count_rate_hz"] == 100.0 and m["irf"]["sigma_ps"] == 30.0
    c.write(str(tmp_path / "m.h5"))
    assert umbra.read_capture(str(tmp_path / "m.h5")).sensor_model == m
    with pytest.raises(umbra.Error, match="dark_count_rate_hz"):
        c.sensor_model = {"dark_count_rate_hz": "fast"}


def test_tal_only_file_holds_no_umbra_group(tmp_path):
    c = umbra.Capture.from_arrays(H=random_h((T, 2, 2)), sensor_grid_xyz=grid_points(2, 2),
                                  laser_grid_xyz=grid_points(2, 2), delta_t=0.01)
    c.write(str(tmp_path / "t.h5"), tal_only=True)
    back = umbra.read_capture(str(tmp_path / "t.h5"))
    np.testing.assert_array_equal(back.H, c.H)
    assert umbra.detect_format(str(tmp_path / "t.h5")) == "tal"


@pytest.mark.parametrize("kwargs, message", [
    (dict(H=np.zeros((T, 2, 2, 2), np.float32)), "expected rank 2"),
    (dict(sensor_grid_xyz=grid_points(3, 2)), "sensor_grid_xyz: holds 6 points but H has 4 sensor positions"),
    (dict(laser_grid_xyz=grid_points(3, 1)), "3 laser points do not pair with 4 sensor points"),
    (dict(delta_t=-1.0), "delta_t: must be positive"),
    (dict(sensor_grid_xyz=np.zeros((2, 2, 2))), "sensor_grid_xyz: expected points shaped"),
    (dict(raw_counts=np.zeros((T, 2, 2), np.float32)), "raw_counts: expected integer counts"),
    (dict(H=-np.ones((T, 2, 2), np.int32)), "outside 0..2^32-1"),
])
def test_from_arrays_errors_name_the_argument(kwargs, message):
    args = dict(H=np.zeros((T, 2, 2), np.float32), sensor_grid_xyz=grid_points(2, 2),
                laser_grid_xyz=grid_points(2, 2), delta_t=0.01)
    args.update(kwargs)
    with pytest.raises(umbra.Error, match=message.replace("^", r"\^").replace(".", r"\.")):
        umbra.Capture.from_arrays(**args)


def test_read_errors_carry_the_cli_message(tmp_path, run_cli):
    bad = tmp_path / "not_a_capture.h5"
    bad.write_bytes(b"this is not HDF5")
    for path in (bad, tmp_path / "missing.h5"):
        with pytest.raises(umbra.Error) as e:
            umbra.read_capture(str(path))
        assert isinstance(e.value, RuntimeError)
        cli = run_cli("info", path, check=False)
        assert cli.returncode == 1
        assert cli.stderr.strip() == f"umbra info: {e.value}"
        assert "\n" not in str(e.value)


def test_real_lct_capture(shared_data, run_cli):
    path = shared_data / "lct" / "data_exit_sign.mat"
    if not path.is_file():
        pytest.skip(f"{path} not found")
    c = umbra.read_capture(str(path))
    assert c.layout == "confocal_grid"
    assert c.H.shape == (2048, 64, 64)
    assert c.delta_t == pytest.approx(299792458.0 * 4e-12)
    assert c.raw_counts is not None and c.raw_counts.dtype == np.uint32
    np.testing.assert_array_equal(c.raw_counts, c.H)
    # The wall grid spans the stored width (0.40 m half side) as cell centres.
    xyz = c.sensor_grid_xyz
    assert xyz.shape == (64, 64, 3)
    assert xyz[:, :, 0].max() == pytest.approx(0.4 - 0.4 / 64, abs=1e-9)
    info = run_cli("info", "--json", path).stdout
    import json
    assert json.loads(info)["measurements"] == c.num_measurements == c.summary()["measurements"]


def test_auxiliary_arrays_and_provenance_round_trip(tmp_path):
    volts = np.arange(8.0).reshape(4, 2)
    c = umbra.Capture.from_arrays(H=random_h((T, 2, 2)), sensor_grid_xyz=grid_points(2, 2),
                                  laser_grid_xyz=grid_points(2, 2), delta_t=0.01,
                                  auxiliary={"galvo_voltage_V": volts}, provenance={"lab": "test", "n": 3})
    c.write(str(tmp_path / "a.h5"))
    back = umbra.read_capture(str(tmp_path / "a.h5"))
    np.testing.assert_array_equal(back.auxiliary["galvo_voltage_V"], volts)
    assert back.provenance == {"lab": "test", "n": 3}


def test_real_galvo_nonconfocal_folder(shared_data, run_cli):
    folder = shared_data / "galvo-nonconfocal"
    if not (folder / "data_tuan.mat").is_file():
        pytest.skip(f"{folder} not found")
    c = umbra.read_capture(str(folder))
    assert c.layout == "pair_list" and not c.is_confocal
    assert c.H.shape == (1024, 64, 64)
    assert c.laser_grid_xyz.shape == c.sensor_grid_xyz.shape == (64, 64, 3)
    assert c.t_accounts_first_and_last_bounces
    assert c.auxiliary["galvo_voltage_laser_V"].shape == (4096, 2)
    assert sorted(c.acquisition_order) == list(range(4096))  # a permutation: the serpentine scan
    import json
    cli = json.loads(run_cli("info", "--json", folder).stdout)
    summary = c.summary()  # what `umbra info` says of the capture itself (it adds file, format, analyses)
    assert summary["measurements"] == 4096
    assert {k: cli[k] for k in summary} == summary
