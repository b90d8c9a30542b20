"""The screw drives: static maps per direction from the constant-speed runs, the asymmetry and what it costs an
SMC whose estimate is ``F_s sign(v)``, and the start-stop runs taken or refused."""
from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from frictionlib.datasets import DRIVES, load_start_stop_run, load_steady_state_folder
from frictionlib.identification import RecordSettings, identify_constant_speed_runs, identify_record
from frictionlib.identification.record_smc import ConstantSpeedIdentification
from frictionlib.validation import one_of
from frictionlib.book.ch09_real_friction.settings import RealDataSettings, estimate_row

__all__ = ["DriveIdentification", "identify_drive", "drive_runs", "drive_points", "drive_curves",
           "drive_map_table", "payload_torque", "asymmetry_table", "drive_smc_rows", "start_stop_attempts"]


@dataclass(frozen=True, eq=False)
class DriveIdentification:
    """One drive's steady-state folder identified: ``drive`` (name), ``folder`` (the loaded runs) and
    ``result`` (:class:`~frictionlib.identification.record_smc.ConstantSpeedIdentification`, motor side:
    rad/s and N m)."""

    drive: str
    folder: object
    result: ConstantSpeedIdentification


def identify_drive(config, data: RealDataSettings, settings: RecordSettings, drive: str) -> DriveIdentification:
    """The static maps and the sliding band of a drive's constant-speed runs (motor side)."""
    one_of("drive", drive, tuple(DRIVES))
    path = config.external_path("screwdrives", "experiments", drive, "steady_state", data.payload_folder)
    folder = load_steady_state_folder(path, drive, data.annotated_rows)
    result = identify_constant_speed_runs([r.data["motor_velocity_rad_s"].to_numpy() for r in folder.runs],
                                          [r.data["motor_torque_Nm"].to_numpy() for r in folder.runs],
                                          settings, "rad/s", "N m")
    return DriveIdentification(drive=drive, folder=folder, result=result)


def drive_runs(drives) -> pd.DataFrame:
    """Per drive: its kind, the runs per direction, the commanded speed range [rpm] and the annotated rows."""
    rows = []
    for d in drives:
        t = d.folder.table
        rows.append({"drive": d.drive, "kind": DRIVES[d.drive].kind, "runs": len(t),
                     "runs +": int((t["direction"] > 0).sum()), "runs -": int((t["direction"] < 0).sum()),
                     "slowest_rpm": float(t["commanded_speed_rpm"].abs().min()),
                     "fastest_rpm": float(t["commanded_speed_rpm"].abs().max()),
                     "annotated rows": len(d.folder.annotations),
                     "annotation action": ", ".join(sorted({a.action for a in d.folder.annotations})) or "-"})
    return pd.DataFrame(rows).astype({"drive": object, "kind": object, "annotation action": object})


def drive_points(drives) -> pd.DataFrame:
    """Every run's sliding point: drive, direction, speed |v| [rad/s], level |T| [N m], its spread and the
    residual about the selected map (in the level's sign: positive above the map)."""
    frames = []
    for d in drives:
        p = d.result.maps.points
        sign = np.sign(p.speed)
        frames.append(pd.DataFrame({"drive": d.drive, "direction": sign.astype(int), "speed": np.abs(p.speed),
                                    "level": np.abs(p.force), "spread": p.spread,
                                    "residual": d.result.maps.residuals() * sign}))
    return pd.concat(frames, ignore_index=True).astype({"drive": object})


def drive_curves(drives, points: int) -> pd.DataFrame:
    """The selected map of each drive and direction on a log grid over its runs' speeds."""
    frames = []
    for d in drives:
        p = d.result.maps.points
        for sign in (1, -1):
            speeds = np.abs(p.speed[np.sign(p.speed) == sign])
            grid = np.geomspace(speeds.min(), speeds.max(), points)
            frames.append(pd.DataFrame({"drive": d.drive, "direction": sign, "speed": grid,
                                        "level": np.abs(d.result.maps.curve(sign * grid))}))
    return pd.concat(frames, ignore_index=True).astype({"drive": object})


def drive_map_table(drives) -> pd.DataFrame:
    """Every map parameter of every drive with its interval."""
    frames = []
    for d in drives:
        t = d.result.maps.table().drop(columns=["bootstrap std"])
        t.insert(0, "drive", d.drive)
        frames.append(t)
    out = pd.concat(frames, ignore_index=True)
    return out.rename(columns={"ci low": "low", "ci high": "high"}).astype({"drive": object})


def payload_torque(drive: str, data: RealDataSettings) -> float:
    """``2 m g p / (2 pi)`` [N m]: the difference of the motor torques up and down a loss-free lead screw of
    lead ``p`` that lifts the payload ``m`` one way and lowers it the other (NaN for a drive without a lead)."""
    lead = DRIVES[drive].lead
    return float("nan") if lead is None else 2.0 * data.payload_mass * data.gravity * lead / (2.0 * np.pi)


def asymmetry_table(drives, data: RealDataSettings) -> pd.DataFrame:
    """Per drive: the Coulomb levels per direction, their difference with its interval, the payload's torque
    difference (:func:`payload_torque`), and the sliding band an SMC needs with a symmetric estimate
    ``F_s sign(v)`` against the widest band of a per-direction estimate (its ``f_p``), with their ratio."""
    rows = []
    for d in drives:
        cv = d.result.maps.coulomb_viscous
        dfc = d.result.maps.asymmetry["dFc"]
        fp_sym = d.result.sliding_uncertainty.value
        fp_dir = max(f_p.value for _, f_p in d.result.per_direction.values())
        rows.append({"drive": d.drive, "kind": DRIVES[d.drive].kind, "Fc+": cv["+"]["Fc"].value,
                     "Fc-": cv["-"]["Fc"].value, "dFc": dfc.value, "dFc low": dfc.ci_low, "dFc high": dfc.ci_high,
                     "asymmetric": bool(d.result.maps.asymmetric), "payload torque": payload_torque(d.drive, data),
                     "F_s": d.result.static_friction.value, "f_p symmetric": fp_sym, "f_p per direction": fp_dir,
                     "band ratio": fp_sym / fp_dir})
    return pd.DataFrame(rows).astype({"drive": object, "kind": object})


def drive_smc_rows(drives) -> list[dict]:
    rows = []
    for d in drives:
        r = d.result
        rows += [estimate_row(d.drive, "F_s", r.static_friction, "N m"),
                 estimate_row(d.drive, "f_p", r.sliding_uncertainty, "N m")]
        for name, (F_s, f_p) in r.per_direction.items():
            rows += [estimate_row(d.drive, f"F_s ({name})", F_s, "N m"),
                     estimate_row(d.drive, f"f_p ({name})", f_p, "N m")]
    return rows


def start_stop_attempts(config, data: RealDataSettings, settings: RecordSettings) -> pd.DataFrame:
    """Each start-stop run of each drive through :func:`~frictionlib.identification.identify_record` (mass
    estimated): identified (with ``F_s``, ``f_p`` and how many samples the transition after the reversal
    spans; ``reason``: what it could not identify, and why) or refused (with the identification's reason)."""
    rows = []
    for drive in data.drives:
        folder = config.external_path("screwdrives", "experiments", drive, "start_stop")
        for path in sorted(folder.glob("*.csv"), key=lambda p: (len(p.name), p.name)):
            run = load_start_stop_run(path, drive, data.annotated_rows)
            record = run.motion_record()
            row = {"drive": drive, "run": path.name, "period_s": run.sampling_period,
                   "speed_rpm": run.commanded_speed_rpm}
            try:
                ident = identify_record(record, settings)
            except ValueError as exc:
                reason = str(exc).split(": ", 1)[-1] if str(exc).startswith("record ") else str(exc)
                row.update(outcome="refused", reason=reason)
            else:
                seg, smc = ident.segmentation, ident.smc
                speed = float(np.median(np.abs(seg.sliding["speed"])))
                reason = "; ".join(f"{k}: {v}" for k, v in ident.not_identified.items())
                row.update(outcome="identified", reason=reason, F_s=smc.static_friction.value,
                           f_p=smc.sliding_uncertainty.value, reversals=seg.n_reversals,
                           transition_samples=smc.presliding_distance.value / (speed * record.period))
            rows.append(row)
    cols = ["drive", "run", "period_s", "speed_rpm", "outcome", "F_s", "f_p", "reversals", "transition_samples",
            "reason"]
    return pd.DataFrame(rows).reindex(columns=cols).astype({"drive": object, "run": object, "outcome": object,
                                                            "reason": object})
