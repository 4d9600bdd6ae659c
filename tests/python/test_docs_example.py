"""The example of docs/python.md runs as written (on the real exit sign, matplotlib without a display)."""
import os
import pathlib
import re

import pytest

pytest.importorskip("umbra", reason="the umbra Python module is not built (PYTHONPATH=build/python)")

DOC = pathlib.Path(__file__).resolve().parents[2] / "docs" / "python.md"


def test_docs_example_runs(shared_data, tmp_path, monkeypatch):
    pytest.importorskip("matplotlib", reason="matplotlib is not installed (python3-matplotlib)")
    exit_sign = shared_data / "lct" / "data_exit_sign.mat"
    if not exit_sign.is_file():
        pytest.skip(f"{exit_sign} not found")
    code = re.search(r"```python\n(.*?)```", DOC.read_text(), re.S).group(1)
    code = code.replace("../shared/data/lct/data_exit_sign.mat", str(exit_sign))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    monkeypatch.chdir(tmp_path)
    scope = {}
    exec(compile(code, str(DOC), "exec"), scope)
    # The exit sign stands 0.77-0.86 m from the wall (docs/reconstruction.md).
    import numpy as np
    assert 0.7 < np.nanmedian(scope["r"].depth) < 0.9
    scope["plt"].savefig(os.environ.get("UMBRA_DOCS_FIGURE", str(tmp_path / "example.png")))
    assert (tmp_path / "mine.h5").is_file()
