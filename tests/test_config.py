"""The explicit configuration: what it loads, and the errors for missing or malformed inputs."""
import json
import shutil

import pytest

from frictionlib.book.config import REQUIRED_INPUTS, BookConfig, Setup
from frictionlib.controllers import SlidingModeParams
from frictionlib.friction.asperity import AsperityParams
from frictionlib.params import PACKAGE_DATA
from frictionlib.book import manifest
from frictionlib.book.results import MissingResultError, ResultStore


def _copy_inputs(tmp_path):
    folder = tmp_path / "inputs"
    folder.mkdir()
    for p in PACKAGE_DATA.glob("*.json"):
        shutil.copy(p, folder / p.name)
    return folder


def test_default_configuration_reads_the_package_data():
    config = BookConfig.load()
    assert config.inputs == PACKAGE_DATA.resolve()
    assert isinstance(config.plant, AsperityParams)
    assert config.setup.plant_step == pytest.approx(config.setup.control_period / config.setup.substeps)
    assert config.setup.plant == "asperity" and config.plant_kind.params_type is AsperityParams
    assert config.results.folder == config.inputs / "results"
    assert "table2" in config.paper
    # chapter settings are sections, parsed by their owner
    params = config.section("derivation_check", SlidingModeParams)
    assert isinstance(params, SlidingModeParams)


def test_configuration_is_read_only():
    config = BookConfig.load()
    with pytest.raises(TypeError):
        config.paper["table2"] = {}
    with pytest.raises(Exception):
        config.setup = None


@pytest.mark.parametrize("name", sorted(REQUIRED_INPUTS))
def test_missing_input_names_the_file(tmp_path, name):
    folder = _copy_inputs(tmp_path)
    (folder / name).unlink()
    with pytest.raises(FileNotFoundError, match=name.replace(".", r"\.")):
        BookConfig.load(folder)


def test_truncated_input_names_file_and_line(tmp_path):
    folder = _copy_inputs(tmp_path)
    text = (folder / "noise.json").read_text()
    (folder / "noise.json").write_text(text[: len(text) // 2])
    with pytest.raises(ValueError, match=r"noise\.json: not valid JSON at line \d+"):
        BookConfig.load(folder)


def test_bad_value_names_file_and_parameter(tmp_path):
    folder = _copy_inputs(tmp_path)
    d = json.loads((folder / "setup.json").read_text())
    d["control_period"] = -1.0
    (folder / "setup.json").write_text(json.dumps(d))
    with pytest.raises(ValueError, match=r"setup\.json.*control_period"):
        BookConfig.load(folder)
    d["control_period"] = 1e-3
    del d["substeps"]
    (folder / "setup.json").write_text(json.dumps(d))
    with pytest.raises(ValueError, match=r"setup\.json.*missing parameter.*substeps"):
        BookConfig.load(folder)


def test_missing_section_and_key(tmp_path):
    config = BookConfig.load()
    with pytest.raises(KeyError, match="no_such_settings.json"):
        config.section("no_such_settings")
    with pytest.raises(KeyError, match="no entry 'nope'"):
        config.section("identification", key="nope")


def test_missing_result_names_file_step_and_command(tmp_path):
    config = BookConfig.load().with_results(tmp_path / "results")
    # no manifest in the folder: the file and the command
    with pytest.raises(MissingResultError, match=r"gms_identified\.json is missing: run `make results`"):
        config.results.identified_gms()
    # the folder's manifest names the step that produced it
    manifest.write(config.results.folder, {"gms_identified": {"products": {"gms_identified.json": "0" * 64}}})
    with pytest.raises(MissingResultError, match=r"gms_identified\.json is missing.*step 'gms_identified'.*make results"):
        config.results.identified_gms()
    with pytest.raises(MissingResultError, match=r"no_such_table\.csv is missing: run `make results`"):
        config.results.read_csv("no_such_table.csv")


def test_result_store_refuses_paths_outside_its_folder(tmp_path):
    store = ResultStore(tmp_path)
    for bad in ("", "../x.csv", "/etc/passwd", None):
        with pytest.raises(ValueError, match="name"):
            store.path(bad)
    with pytest.raises(TypeError, match="DataFrame"):
        store.write_csv("x.csv", {"a": [1]})


def test_setup_validation():
    with pytest.raises(ValueError, match="substeps"):
        Setup(plant="asperity", plant_mass=1.0, control_period=1e-3, substeps=0)
    with pytest.raises(TypeError, match="substeps"):
        Setup(plant="asperity", plant_mass=1.0, control_period=1e-3, substeps="ten")
    with pytest.raises(ValueError, match="plant_mass"):
        Setup(plant="asperity", plant_mass=float("nan"), control_period=1e-3, substeps=10)
    with pytest.raises(ValueError, match="plant must be one of .*'asperity'.*'dahl'"):
        Setup(plant="dahl", plant_mass=1.0, control_period=1e-3, substeps=10)
