"""The wheel: built from the repository, installed non-editable into a fresh environment, used from elsewhere."""
import os
import shutil
import subprocess
import sys
import sysconfig
import textwrap
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]

SCRIPT = textwrap.dedent("""
    import frictionlib, numpy as np
    from pathlib import Path
    from frictionlib.book.config import BookConfig
    from frictionlib.controllers import SlidingMode, SlidingModeParams
    from frictionlib.book.ch01_derivation.experiments import reaching_condition_check
    from frictionlib.metrics import rms_error
    from frictionlib.references import filtered_random
    from frictionlib.simulate import simulate

    print("package", Path(frictionlib.__file__).parent)
    config = BookConfig.load()
    print("inputs", config.inputs)
    table = reaching_condition_check(config.section("derivation_check", SlidingModeParams))
    print("reaching", table["holds"].iloc[0])
    ref = filtered_random(config.reference, seeds=[1], duration=1.5, period=config.setup.control_period)
    result = simulate(config.book_plant(), SlidingMode(config.section("derivation_check", SlidingModeParams)),
                      ref, substeps=config.setup.substeps)
    print("rms", float(rms_error(result.error, ref.period, 0.5)[0]))
""")


@pytest.fixture(scope="module")
def installed(tmp_path_factory):
    tmp = tmp_path_factory.mktemp("wheel")
    # build from a copy of the package's sources, so that the build writes nothing into the tree
    source = tmp / "source"
    (source / "data").mkdir(parents=True)
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(REPO / name, source / name)
    for p in (REPO / "data").glob("*.json"):
        shutil.copy(p, source / "data" / p.name)
    shutil.copytree(REPO / "frictionlib", source / "frictionlib", symlinks=True,
                    ignore=shutil.ignore_patterns("__pycache__"))
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(tmp), str(source)],
                   check=True, capture_output=True)
    wheel = next(tmp.glob("frictionlib-*.whl"))
    env = tmp / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(env)], check=True)
    python = env / "bin" / "python"
    site = subprocess.run([python, "-c", "import sysconfig; print(sysconfig.get_paths()['purelib'])"],
                          check=True, capture_output=True, text=True).stdout.strip()
    # the dependencies come from this environment (a .pth adds its site-packages after the new one's,
    # so the wheel's frictionlib is the one imported); the wheel itself is installed by pip, not editable
    Path(site, "dependencies.pth").write_text(sysconfig.get_paths()["purelib"] + "\n")
    subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "-q", "--no-compile",
                    "--target", site, str(wheel)], check=True, capture_output=True)
    return python, Path(site), tmp


def test_wheel_ships_the_input_parameter_sets(installed):
    _, site, _ = installed
    shipped = {p.name for p in (site / "frictionlib" / "data").glob("*.json")}
    repo = {p.name for p in (REPO / "data").glob("*.json")}
    assert shipped == repo
    assert not (site / "frictionlib" / "data" / "results").exists(), "derived results stay in the repository"


def test_installed_wheel_runs_an_experiment_outside_the_repository(installed):
    python, site, tmp = installed
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    out = subprocess.run([python, "-c", SCRIPT], cwd=tmp, env=env, check=True, capture_output=True,
                         text=True).stdout
    lines = dict(line.split(" ", 1) for line in out.strip().splitlines())
    assert Path(lines["package"]).is_relative_to(site), lines["package"]
    assert Path(lines["inputs"]).is_relative_to(site)
    assert float(lines["reaching"]) == 1.0
    assert 0 < float(lines["rms"]) < 1e-3
