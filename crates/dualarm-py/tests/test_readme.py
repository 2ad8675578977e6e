"""The Python examples of the READMEs run as written (from the repository's root)."""

import os
import re

import pytest

from conftest import REPO

READMES = [REPO / "README.md", REPO / "crates" / "dualarm-py" / "README.md"]


def python_blocks(path):
    return re.findall(r"```python\n(.*?)```", path.read_text(), flags=re.S)


@pytest.mark.parametrize("readme", READMES, ids=lambda p: str(p.relative_to(REPO)))
def test_readme_python_blocks_run(readme, monkeypatch):
    blocks = python_blocks(readme)
    assert blocks, f"{readme} has no python block"
    monkeypatch.chdir(REPO)
    for block in blocks:
        namespace = {}
        exec(compile(block, str(readme), "exec"), namespace)
        assert "dualarm" in namespace
        if "k" in namespace:
            assert namespace["k"].jacobian.shape == (6, 7)
        if "status" in namespace:
            assert namespace["status"].ok and namespace["status"].levels[0].met
        if "summary" in namespace:
            assert namespace["summary"]["max_relative_position_error_m"] < 1e-6
    assert os.getcwd() == str(REPO)
