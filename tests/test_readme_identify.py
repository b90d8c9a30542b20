"""The README's worked example of "Identify your own stage" is what the command prints today (issue 22).

The README pastes the command lines and their output for a shipped screw-drive run; this test runs the same
two lines in a scratch folder and requires the same text, so the how-to cannot drift from the code.
"""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[1]


def _example() -> tuple[list[str], str]:
    text = (ROOT / "README.md").read_text()
    section = text[text.index("**Worked example: a shipped screw drive.**"):]
    blocks = re.findall(r"```\n(.*?)```", section, flags=re.S)
    commands, printed = blocks[0].strip().splitlines(), blocks[1]
    return commands, printed


def test_the_readme_example_prints_what_the_readme_shows(tmp_path):
    commands, printed = _example()
    assert commands[0].startswith("python -c ") and commands[1].startswith("python -m frictionlib.identify ")
    export = commands[0][len("python -c "):].strip().strip('"').replace("data/external", str(ROOT / "data/external"))
    subprocess.run([sys.executable, "-c", export], cwd=tmp_path, check=True)
    arguments = commands[1].split()[3:]
    out = subprocess.run([sys.executable, "-m", "frictionlib.identify", *arguments], cwd=tmp_path,
                         capture_output=True, text=True, check=True).stdout
    assert out.strip() == printed.strip()
    assert (tmp_path / "drive1_200rpm.json").is_file()
