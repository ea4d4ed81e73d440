"""Documentation that cannot rot: every Python block of the README and every script in examples/ runs, and every
command the README lists exists."""

import re
import subprocess
import sys
from pathlib import Path

import pytest
from cli_helpers import cli

ROOT = Path(__file__).resolve().parents[2]
README = (ROOT / "README.md").read_text()
PY_BLOCKS = re.findall(r"```python\n(.*?)```", README, flags=re.S)
EXAMPLES = sorted((ROOT / "examples").glob("*.py"))
# options an example is run with here: the bus controller's machine paced at 8x the wall clock (its default 1x makes
# the test last the cycle's 17 s; the two-process test in tests/realtime checks the loop itself)
EXAMPLE_OPTIONS = {"bus_controller.py": ["--rt-factor", "8"]}


def test_readme_has_python_blocks_and_examples_exist():
    assert len(PY_BLOCKS) >= 2 and len(EXAMPLES) >= 3


@pytest.mark.parametrize("i", range(len(PY_BLOCKS)))
def test_readme_python_block_runs(i, tmp_path):
    r = subprocess.run([sys.executable, "-c", PY_BLOCKS[i]], cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip()  # each block prints what it computed
    assert list(tmp_path.iterdir()) == []  # and writes nothing


@pytest.mark.parametrize("script", EXAMPLES, ids=[p.name for p in EXAMPLES])
def test_example_runs(script, tmp_path):
    r = subprocess.run(
        [sys.executable, str(script), str(tmp_path / "out"), *EXAMPLE_OPTIONS.get(script.name, [])],
        cwd=tmp_path,
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip()


def _readme_commands():
    cmds = set()
    for m in re.finditer(r"`mobilecosim ([^`]+)`", README):
        words = []
        for tok in m.group(1).split():
            if not re.fullmatch(r"[a-z][a-z\-]*", tok):
                break
            words.append(tok)
        if words:
            cmds.add(tuple(words[:2]))
    return sorted(cmds)


@pytest.mark.parametrize("words", _readme_commands(), ids=" ".join)
def test_readme_command_exists(words):
    r = cli(*words, "--help")
    assert r.returncode == 0, r.stderr
