"""The README's tour runs as printed (its own asserts compare against Pinocchio and the paper)."""

import re
from pathlib import Path


def test_readme_tour_runs(capsys):
    text = (Path(__file__).resolve().parents[1] / "README.md").read_text()
    blocks = re.findall(r"```python\n(.*?)```", text, flags=re.S)
    assert blocks, "README has no python block"
    for block in blocks:
        exec(compile(block, "README.md", "exec"), {})
    out = capsys.readouterr().out
    assert "2-2-2 16 6" in out
