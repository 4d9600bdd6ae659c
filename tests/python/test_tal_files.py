"""Native files through tal's reader (github.com/diegoroyo/tal, tal/io/capture_data.py): its rules encoded
here with h5py and PyYAML (every top-level key one of NLOSCaptureData's fields, enums with tal's values,
scene_info YAML), and tal's own reader when tal is installed. Every layout written from arrays and read
back, by Umbra and by tal's rules, keeps its exact shapes."""
import numpy as np
import pytest

umbra = pytest.importorskip("umbra", reason="the umbra Python module is not built (PYTHONPATH=build/python)")

from test_capture import LAYOUTS, T, assert_same_capture, grid_points, random_h  # noqa: E402

# NLOSCaptureData's fields between _start and _end: tal raises "raw_data contains unknown key" otherwise.
TAL_KEYS = {"H", "H_format", "sensor_xyz", "sensor_grid_xyz", "sensor_grid_normals", "sensor_grid_format",
            "laser_xyz", "laser_grid_xyz", "laser_grid_normals", "laser_grid_format", "volume_format",
            "delta_t", "t_start", "t_accounts_first_and_last_bounces", "scene_info"}
H_FORMATS = {"T_Sx_Sy": 1, "T_Lx_Ly_Sx_Sy": 2, "T_Si": 3, "T_Li_Si": 4}  # tal.enums.HFormat
GRID_FORMATS = {"N_3": 1, "X_Y_3": 2}  # tal.enums.GridFormat


def read_as_tal(path):
    """tal's read_hdf5 and NLOSCaptureData.__init__ checks: a dict of what tal would hold."""
    h5py = pytest.importorskip("h5py", reason="h5py is not installed (python3-h5py)")
    yaml = pytest.importorskip("yaml", reason="PyYAML is not installed (python3-yaml)")
    with h5py.File(path, "r") as f:
        unknown = set(f.keys()) - TAL_KEYS
        assert not unknown, f"tal raises 'raw_data contains unknown key' for {sorted(unknown)}"
        data = {}
        for key in f.keys():
            value = f[key][()]
            if isinstance(value, np.ndarray) and value.size == 1:
                value = np.squeeze(value)[()]
            data[key] = value
        attrs = dict(f.attrs)
    assert int(data["H_format"]) in H_FORMATS.values()
    assert int(data["sensor_grid_format"]) in GRID_FORMATS.values()
    assert int(data["laser_grid_format"]) in GRID_FORMATS.values()
    data["scene_info"] = yaml.load(data["scene_info"], Loader=yaml.Loader)
    return data, attrs


def capture_of(layout, **kwargs):
    shape, sensors, lasers = LAYOUTS[layout]
    return umbra.Capture.from_arrays(H=kwargs.pop("H", random_h(shape)), sensor_grid_xyz=sensors,
                                     laser_grid_xyz=lasers, delta_t=0.0048, t_start=0.25,
                                     scene_info="original_format: TEST\nvolume: {size: [1, 2, 3]}\n", **kwargs)


@pytest.mark.parametrize("tal_only", [False, True])
@pytest.mark.parametrize("layout", sorted(LAYOUTS))
def test_every_layout_reads_back_with_its_exact_shapes(layout, tal_only, tmp_path):
    c = capture_of(layout)
    path = str(tmp_path / "c.h5")
    c.write(path, tal_only=tal_only)
    back = umbra.read_capture(path)
    assert back.H.shape == c.H.shape == LAYOUTS[layout][0]
    assert back.sensor_grid_xyz.shape == c.sensor_grid_xyz.shape
    assert back.laser_grid_xyz.shape == c.laser_grid_xyz.shape
    np.testing.assert_array_equal(back.H, c.H)
    if not tal_only:
        assert_same_capture(c, back)
    # Through tal's rules too: H as tal holds it, time-first with the same shape.
    data, _ = read_as_tal(path)
    np.testing.assert_array_equal(data["H"], c.H)
    np.testing.assert_array_equal(data["sensor_grid_xyz"], c.sensor_grid_xyz)
    assert data["scene_info"] == {"original_format": "TEST", "volume": {"size": [1, 2, 3]}}


def test_umbras_data_is_in_root_attributes_tal_never_reads(tmp_path):
    import json
    counts = np.random.default_rng(2).poisson(4.0, (T, 4, 3)).astype(np.uint32)
    c = capture_of("single_laser_grid", H=counts, sensor_model={"dead_time_ns": 22.0},
                   provenance={"lab": "test"}, auxiliary={"volts": np.arange(6.0)})
    c.write(str(tmp_path / "n.h5"))
    data, attrs = read_as_tal(str(tmp_path / "n.h5"))
    assert data["H"].dtype == np.uint32  # counts stored once, as integers
    np.testing.assert_array_equal(data["H"], counts)
    meta = json.loads(attrs["umbra"])
    assert meta["format_version"] == 2
    assert meta["geometry"]["layout"] == "single_laser_grid"
    assert meta["sensor_model"]["dead_time_ns"] == 22.0
    assert meta["provenance"] == {"lab": "test"}
    np.testing.assert_array_equal(attrs["umbra_auxiliary:volts"], np.arange(6.0))
    back = umbra.read_capture(str(tmp_path / "n.h5"))
    assert back.sensor_model == c.sensor_model and back.provenance == {"lab": "test"}
    np.testing.assert_array_equal(back.raw_counts, counts)


def test_tals_own_reader_opens_native_files(tmp_path):
    tal = pytest.importorskip("tal", reason="tal (pip install y-tal) is not installed")
    for layout in sorted(LAYOUTS):
        c = capture_of(layout)
        c.write(str(tmp_path / f"{layout}.h5"))
        data = tal.io.read_capture(str(tmp_path / f"{layout}.h5"))
        np.testing.assert_array_equal(data.H, c.H)
        assert data.scene_info["original_format"] == "TEST"
