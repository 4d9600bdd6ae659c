"""Shared fixtures of the Python module's tests: the module (skipped with a message when it was not built),
the CLI binary and the real recordings (../shared/data; tests skip when absent)."""
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]

umbra = pytest.importorskip(
    "umbra", reason="the umbra Python module is not built (needs pybind11-dev, python3-dev, python3-numpy; "
    "set PYTHONPATH=build/python)")


@pytest.fixture(scope="session")
def shared_data():
    path = pathlib.Path(os.environ.get("UMBRA_SHARED_DATA", REPO.parent / "shared" / "data"))
    if not path.is_dir():
        pytest.skip(f"real recordings not found at {path} (../shared/data)")
    return path


@pytest.fixture(scope="session")
def umbra_bin():
    path = pathlib.Path(os.environ.get("UMBRA_BIN", REPO / "build" / "tools" / "umbra"))
    if not path.is_file():
        pytest.skip(f"the umbra CLI is not built at {path} (set UMBRA_BIN)")
    return str(path)


@pytest.fixture(scope="session")
def run_cli(umbra_bin):
    def run(*args, check=True):
        r = subprocess.run([umbra_bin, *map(str, args)], capture_output=True, text=True)
        if check and r.returncode != 0:
            raise AssertionError(f"umbra {' '.join(map(str, args))} failed: {r.stderr}")
        return r
    return run
