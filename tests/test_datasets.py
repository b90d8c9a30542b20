"""The loaders of the real data sets: every file of both sets, SI units, signs, and clear errors for bad copies.

Bad copies are written to pytest's tmp_path (never into the tree) from the real files, with one defect
each; the error must name the file and the line.
"""
from pathlib import Path

import numpy as np
import pytest

from frictionlib.datasets import (DRIVES, DataFileError, load_start_stop_run, load_steady_state_folder,
                                  load_steady_state_run, load_tribometer, read_epos)
from frictionlib.book.config import BookConfig

CONFIG = BookConfig.load()
TRIBOMETER = CONFIG.external_path("tribometer", "test_data_2.txt")
EXPERIMENTS = CONFIG.external_path("screwdrives", "experiments")
STEADY = {d: EXPERIMENTS / d / "steady_state" / "0.096kg" for d in DRIVES}
STEADY_FILES = sorted((d, p) for d in DRIVES for p in STEADY[d].glob("*.csv"))
START_STOP_FILES = sorted((d, p) for d in DRIVES for p in (EXPERIMENTS / d / "start_stop").glob("*.csv"))
ANNOTATED = {"1.csv": ("0.000;0;-1200,,was -8.9", -8.9), "2.csv": ("0.000;-1;-800,,was -11.1", -11.1),
             "n1.csv": ("0.000;1;-400,,was 22.1", 22.1)}
RPM = 2 * np.pi / 60


@pytest.fixture(scope="module")
def tribometer():
    return load_tribometer(TRIBOMETER, expected_samples=42579)


# --------------------------------------------------------------------------------------------- the tribometer

def test_tribometer_record_in_si_units(tribometer):
    d = tribometer.data
    assert list(d.columns) == ["time_s", "normal_force_N", "position_m", "friction_force_N"]
    assert d.shape == (42579, 4) and tribometer.file_name == "test_data_2.txt"
    assert d["time_s"].iloc[-1] == pytest.approx(213.784)
    assert np.median(d["normal_force_N"]) == pytest.approx(5.0, abs=0.01)       # 5e6 uN
    assert -0.1101 < d["position_m"].min() < d["position_m"].max() < -0.1097    # -110 mm
    assert np.ptp(d["position_m"]) == pytest.approx(239.7e-6, abs=1e-9)
    assert 2.2 < np.quantile(np.abs(d["friction_force_N"]), 0.9) < 2.7
    steps = np.abs(np.diff(d["position_m"]))
    assert steps[steps > 0].min() == pytest.approx(1e-7, rel=1e-6)              # 0.1 um resolution


def test_tribometer_irregular_steps_are_reported(tribometer):
    irregular = tribometer.irregular_steps
    assert len(irregular) == 179
    assert irregular["time_s"].min() == pytest.approx(2.01) and irregular["time_s"].max() == pytest.approx(3.789)
    assert set(np.round(irregular["step_s"], 6)) == {0.009, 0.01}
    first = irregular.iloc[0]
    assert first["line"] == 403               # the sample at 2.01 s is on line 403 (header on line 1)
    regular = tribometer.regular_part()
    # 400 samples at 200 Hz to 2 s, 179 at 100 Hz to 3.789 s, then 200 Hz to the end
    assert regular["time_s"].iloc[0] == pytest.approx(3.789) and len(regular) == 42579 - 579
    np.testing.assert_allclose(np.diff(regular["time_s"]), 0.005, atol=1e-9)


def test_tribometer_friction_sign_resists_the_motion(tribometer):
    rec = tribometer.motion_record()
    start, stop = tribometer.loaded_interval()
    assert rec.time[0] == pytest.approx(start) and rec.time[-1] == pytest.approx(stop)
    assert 7 < start < 8 and 209 < stop < 211
    v = np.gradient(rec.position, rec.period)
    moving = np.abs(v) > 2e-4
    # in sliding the friction has the sign of the velocity (the file's column is negated)
    assert np.mean(np.sign(rec.friction[moving]) == np.sign(v[moving])) > 0.6
    assert np.mean(rec.friction[moving] * np.sign(v[moving])) > 1.0
    assert rec.resolution == pytest.approx(1e-7, rel=1e-6)
    assert "negated" in tribometer.sign_convention and "negated" in tribometer.data.attrs["sign_convention"]


# --------------------------------------------------------------------------------------------- screw drives

@pytest.mark.parametrize("drive,path", STEADY_FILES, ids=lambda p: getattr(p, "name", p))
def test_every_steady_state_run_loads(drive, path):
    run = load_steady_state_run(path, drive)
    d = run.data
    annotated = drive == "driveNo3" and path.name in ANNOTATED
    assert len(d) == (499 if annotated else 500) and run.record.recorded_samples == 500
    assert len(run.annotations) == (1 if annotated else 0)
    np.testing.assert_allclose(np.diff(d["time_s"]), run.sampling_period, rtol=1e-6)
    assert run.sampling_period == pytest.approx(float(run.record.metadata["Sampling period"][0]) * 1e-3)
    omega = d["motor_velocity_rad_s"].mean()
    assert omega * run.commanded_speed_rpm > 0
    # the mean speed is the commanded one (1 rpm resolution of the recorder; the worm drive's 1 rpm run
    # averages 0.9 rpm)
    assert abs(omega / RPM - run.commanded_speed_rpm) <= max(0.02 * abs(run.commanded_speed_rpm), 0.15)
    torque = d["motor_torque_Nm"]
    assert np.all(np.abs(torque) < 9.84e-3)                  # below the nominal torque (100 %)
    assert torque.mean() * omega > 0                         # the motor drives against friction
    if DRIVES[drive].lead is not None:
        np.testing.assert_allclose(d["nut_velocity_m_s"], d["motor_velocity_rad_s"] * 2e-3 / (2 * np.pi))
        np.testing.assert_allclose(d["nut_force_equivalent_N"] * 2e-3, d["motor_torque_Nm"] * 2 * np.pi)
    else:
        assert "nut_velocity_m_s" not in d


@pytest.mark.parametrize("drive,path", START_STOP_FILES, ids=lambda p: getattr(p, "name", p))
def test_every_start_stop_run_loads(drive, path):
    run = load_start_stop_run(path, drive)
    d = run.data
    assert len(d) == 500 and run.sampling_period == pytest.approx(0.04) and d["time_s"].iloc[-1] == pytest.approx(19.96)
    v = d["motor_velocity_rad_s"].to_numpy()
    top = run.commanded_speed_rpm * RPM
    assert v.max() > 0.5 * top and v.min() < -0.5 * top        # both directions, about the commanded speed
    np.testing.assert_allclose(np.diff(d["motor_angle_rad"]), 0.5 * (v[1:] + v[:-1]) * 0.04)
    record = run.motion_record()
    assert record.position_unit == "rad" and record.force_unit == "N m" and record.n_samples == 500
    if DRIVES[drive].lead is not None:
        linear = run.motion_record(linear=True)
        np.testing.assert_allclose(linear.position, record.position * 2e-3 / (2 * np.pi))
    else:
        with pytest.raises(ValueError, match="no lead"):
            run.motion_record(linear=True)


def test_steady_state_folder_table():
    counts = {"driveNo1": 32, "driveNo2": 30, "driveNo3": 46}
    for drive, folder in STEADY.items():
        result = load_steady_state_folder(folder, drive)
        table = result.table
        assert len(table) == counts[drive] == len(result.runs)
        assert list(table.columns[:8]) == ["file", "commanded_speed_rpm", "direction", "n_samples",
                                           "mean_velocity_rad_s", "std_velocity_rad_s", "mean_torque_Nm",
                                           "std_torque_Nm"]
        assert np.all(np.diff(table["commanded_speed_rpm"]) > 0)
        assert (table["direction"] == 1).sum() == (table["direction"] == -1).sum() == counts[drive] // 2
        assert np.all(np.sign(table["mean_velocity_rad_s"]) == table["direction"])
        assert ("mean_nut_force_equivalent_N" in table) == (DRIVES[drive].lead is not None)
    worm = load_steady_state_folder(STEADY["driveNo3"], "driveNo3")
    # the worm drive needs about twice the torque in the negative direction (README of the data)
    t = worm.table
    assert -t.loc[t.direction == -1, "mean_torque_Nm"].mean() > 1.6 * t.loc[t.direction == 1, "mean_torque_Nm"].mean()


def test_annotated_rows_are_reported_and_handled():
    dropped = load_steady_state_folder(STEADY["driveNo3"], "driveNo3")
    assert len(dropped.annotations) == 3
    report = dropped.annotation_table().set_index("file_name")
    for name, (raw, value) in ANNOTATED.items():
        assert report.loc[name, "line"] == 15 and report.loc[name, "raw"] == raw
        assert report.loc[name, "note"] == f"was {value}" and report.loc[name, "action"].startswith("dropped")
    restored = load_steady_state_run(STEADY["driveNo3"] / "1.csv", "driveNo3", annotated_rows="restore")
    assert len(restored.data) == 500 and restored.record.torque_percent[0] == -8.9
    assert restored.annotations[0].action.startswith("restored")
    dropped_run = load_steady_state_run(STEADY["driveNo3"] / "1.csv", "driveNo3")
    assert dropped_run.data["time_s"].iloc[0] == pytest.approx(0.256)        # the first sample is left out
    np.testing.assert_allclose(restored.data["motor_torque_Nm"].iloc[1:].to_numpy(),
                               dropped_run.data["motor_torque_Nm"].to_numpy())
    with pytest.raises(DataFileError, match=r"1\.csv:15: annotated sample row"):
        load_steady_state_run(STEADY["driveNo3"] / "1.csv", "driveNo3", annotated_rows="raise")
    with pytest.raises(ValueError, match="annotated_rows"):
        read_epos(STEADY["driveNo3"] / "1.csv", annotated_rows="skip")


# --------------------------------------------------------------------------------------------- bad copies

def _copy(tmp_path: Path, source: Path, edit, name: str | None = None) -> Path:
    """A copy of ``source`` in tmp_path, its lines (without endings) passed through ``edit``."""
    lines = source.read_text().splitlines()
    target = tmp_path / (name or source.name)
    target.write_text("\n".join(edit(lines)) + "\n")
    return target


def _replace(index: int, text: str):
    def edit(lines):
        lines[index] = text
        return lines
    return edit


def test_bad_tribometer_copies_name_file_and_line(tmp_path):
    cases = [
        (_replace(0, "Time [s]\tNormal [uN]\tPosition [N]\tFriction [uN]"), r"test_data_2\.txt:1: .*Position \[N\].*length"),
        (_replace(0, "Time [s]\tNormal [uN]\tPosition [mm]\tFriction [kN]"), r":1: .*'kN'"),
        (_replace(0, "Time [s]\tNormal [uN]\tPosition [mm]"), r":1: header has 3 .*columns"),
        (_replace(0, "Zeit [s]\tNormal [uN]\tPosition [mm]\tFriction [uN]"), r":1: header column 1 is 'Zeit \[s\]'"),
        (lambda L: L[:-1] + [L[-1].rsplit("\t", 1)[0]], r":42580: 3 fields, expected 4"),
        (_replace(99, "0.495\t6000\tx\t2000"), r":100: column 'Position \[mm\]': 'x' is not a number"),
        (_replace(99, "0.495\t6000\tnan\t2000"), r":100: .*not a finite number"),
        (_replace(4000, "0.1\t6000\t-110\t2000"), r":4001: time 0\.1 s does not increase"),
        (lambda L: L[:1] + L[1::2], r"median time step is 10 ms"),
    ]
    for edit, message in cases:
        bad = _copy(tmp_path, TRIBOMETER, edit)
        with pytest.raises(DataFileError, match=message):
            load_tribometer(bad)
    truncated = _copy(tmp_path, TRIBOMETER, lambda L: L[:30000])
    with pytest.raises(DataFileError, match=r":30000: 29999 samples, expected 42579"):
        load_tribometer(truncated, expected_samples=42579)
    assert load_tribometer(truncated).n_samples == 29999        # without a stated count it is a shorter record
    irregular = _copy(tmp_path, TRIBOMETER, lambda L: L[:1] + [x for i, x in enumerate(L[1:]) if i % 50 or i < 2])
    with pytest.raises(DataFileError, match=r"time steps differ from the nominal period"):
        load_tribometer(irregular)
    empty = tmp_path / "empty.txt"
    empty.write_text("")
    with pytest.raises(DataFileError, match=r"empty\.txt:1: the file is empty"):
        load_tribometer(empty)
    with pytest.raises(DataFileError, match="no such file"):
        load_tribometer(tmp_path / "missing.txt")


def test_bad_epos_copies_name_file_and_line(tmp_path):
    source = STEADY["driveNo1"] / "10.csv"                  # metadata lines 1-12, names 13, units 14
    cases = [
        (_replace(13, "ms;rpm;mNm"), r"10\.csv:14: column 'Torque actual value averaged' has unit 'mNm', expected '%'"),
        (_replace(13, "s;rpm;%"), r":14: column 'time' has unit 's', expected 'ms'"),
        (_replace(12, ";Velocity actual value;Torque actual value averaged"), r":13: column names"),
        (_replace(7, "Sampling period:;50.000"), r":16: time step 51\.2 ms differs from the sampling period 50 ms"),
        (_replace(7, "Sampling period:;fast"), r":8: column 'Sampling period': 'fast' is not a number"),
        (_replace(6, "Recorded samples:;five hundred"), r":7: 'Recorded samples' must hold one non-negative integer"),
        (_replace(2, "EPOS Version 3.6"), r":3: not a metadata line"),
        (_replace(3, "Index:;0x30D3,,a note"), r":4: unexpected note"),
        (lambda L: L[:-1], r":513: 499 sample rows, but the metadata states Recorded samples: 500"),
        (lambda L: L[:-1] + [L[-1].rsplit(";", 1)[0]], r":514: 2 fields, expected 3"),
        (_replace(100, "4403.200;-10;abc"), r":101: column 'Torque actual value averaged': 'abc' is not a number"),
        (_replace(100, "4300.000;-10;-30.0"), r":101: time 4\.3 s does not increase"),
        (lambda L: [x for x in L if not x.startswith("Recorded")], r"lacks \['Recorded samples'\]"),
        (lambda L: L[:10], r":11: end of file inside the metadata block"),
    ]
    for edit, message in cases:
        bad = _copy(tmp_path, source, edit)
        with pytest.raises(DataFileError, match=message):
            read_epos(bad)
    worm = STEADY["driveNo3"] / "1.csv"
    unreadable_note = _copy(tmp_path, worm, _replace(14, "0.000;0;-1200,,edited"), name="1.csv")
    with pytest.raises(DataFileError, match=r"1\.csv:15: note 'edited' does not read 'was <torque>'"):
        read_epos(unreadable_note, annotated_rows="restore")
    assert len(read_epos(unreadable_note).annotations) == 1              # dropped (and reported) by default


def test_loader_arguments_are_checked(tmp_path):
    with pytest.raises(TypeError, match="path must be a path"):
        load_tribometer(42)
    with pytest.raises(ValueError, match="nominal_period"):
        load_tribometer(TRIBOMETER, nominal_period=0.0)
    with pytest.raises(ValueError, match="expected_samples"):
        load_tribometer(TRIBOMETER, expected_samples=1.5)
    with pytest.raises(ValueError, match="drive must be a ScrewDrive or one of"):
        load_steady_state_run(STEADY["driveNo1"] / "10.csv", "driveNo4")
    with pytest.raises(ValueError, match="lies in the folder of driveNo1, but drive is driveNo2"):
        load_steady_state_run(STEADY["driveNo1"] / "10.csv", "driveNo2")
    renamed = _copy(tmp_path, STEADY["driveNo1"] / "10.csv", lambda L: L, name="ten.csv")
    with pytest.raises(ValueError, match="'<rpm>.csv' or 'n<rpm>.csv'"):
        load_steady_state_run(renamed, "driveNo1")
    # the recorded velocity of 10.csv (+10 rpm in the file name) must not look like a run named n10.csv
    flipped = _copy(tmp_path, STEADY["driveNo1"] / "10.csv", lambda L: L, name="n10.csv")
    with pytest.raises(DataFileError, match="does not have the sign of the commanded -10 rpm"):
        load_steady_state_run(flipped, "driveNo1")
    with pytest.raises(ValueError, match="is not a directory"):
        load_steady_state_folder(tmp_path / "none", "driveNo1")
    (tmp_path / "empty").mkdir()
    with pytest.raises(ValueError, match="holds no"):
        load_steady_state_folder(tmp_path / "empty", "driveNo1")
    with pytest.raises(ValueError, match="only start-stop runs"):
        load_steady_state_run(STEADY["driveNo1"] / "10.csv", "driveNo1").motion_record()
