"""Shared fixtures of the Python module's tests: the CLI binary and the real recordings (../shared/data;
tests skip when absent). Each test file imports umbra with pytest.importorskip, so the suite reports itself
skipped, with the reason, when the module was not built."""
import os
import pathlib
import subprocess

import pytest

REPO = pathlib.Path(__file__).resolve().parents[2]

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
