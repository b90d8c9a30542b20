"""Speed of the friction models: element-updates per second and 10 s plant runs.

For GMS (4 and 10 elements) and the asperity-level plant (if its module
exists): element-updates per second under prescribed motion
(``model.drive``), single run and a batch of 32, and the wall time of a 10 s
run at the 10 kHz plant rate through :func:`frictionlib.plant.simulate_open_loop`
(1 kg mass, a sinusoidal force that makes it stick and slide). The first call
of each compiled path (numba compilation, or loading the cached kernel) is
timed separately and not included in the other numbers. Each timing is the best
of ``--repeats`` runs. Prints a markdown table.

    .venv/bin/python bench/bench_friction.py [--repeats 3] [--batch 32]
"""
from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from frictionlib.friction import GMS, GMSParams
from frictionlib.plant import simulate_open_loop
from frictionlib.book.config import BookConfig

PLANT_STEP = 1e-4  # 10 kHz
DURATION = 10.0  # s
MASS = 1.0  # kg
TARGET_GMS_SINGLE = 1.0  # s, a 10 s single GMS run
TARGET_ASPERITY_BATCH = 30.0  # s, a batch of 32 10 s asperity runs


def gms_model(n_elements: int) -> GMS:
    """A GMS with the plant's magnitudes: total stiffness 1e5 N/m, Coulomb 1 N, static 1.4 N."""
    weights = np.arange(1, n_elements + 1, dtype=float)
    stiffness = 1e5 * weights[::-1] / weights.sum()  # stiff elements break first
    return GMS(GMSParams(k=stiffness, alpha=weights / weights.sum(), Fc=1.0, Fs=1.4, Vs=1e-3, delta=2.0,
                         C=50.0, sigma2=0.4))


def asperity_model():
    """The plant model, or None (with the reason) if its module or parameter file is missing."""
    try:
        from frictionlib.book.config import BookConfig
        from frictionlib.friction.asperity import AsperityModel
        return AsperityModel(BookConfig.load().plant), None
    except (ImportError, FileNotFoundError) as exc:
        return None, f"{type(exc).__name__}: {exc}"


def n_elements_of(model) -> int:
    """Elements (or junctions) per run: the widest per-element array in the state."""
    state = model.initial_state(1)
    return max(int(a.shape[1]) if a.ndim == 2 else 1 for a in state)


def best_time(fn, repeats: int) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def prescribed_motion(batch: int, n: int) -> np.ndarray:
    """Sliding and presliding mixed: sinusoids of 0.5 mm down to 5 um amplitude, 1 Hz."""
    t = PLANT_STEP * np.arange(n)
    amplitude = np.logspace(np.log10(5e-4), np.log10(5e-6), batch)[:, None]
    return amplitude * np.sin(2 * np.pi * t)[None, :]


def force_input(batch: int, n: int) -> np.ndarray:
    """A 1 Hz sinusoidal force of 1.6 down to 1.1 N amplitude: stick near reversals, sliding
    (up to about 0.1 m/s) in between."""
    t = PLANT_STEP * np.arange(1, n + 1)
    amplitude = np.linspace(1.6, 1.1, batch)[:, None]
    return amplitude * np.sin(2 * np.pi * 1.0 * t)[None, :]


_COMPILED = set()


def bench_model(name: str, model, batch: int, repeats: int) -> list[dict]:
    n = int(round(DURATION / PLANT_STEP))
    n_el = n_elements_of(model)
    first_of_kernel = type(model).kernel not in _COMPILED
    _COMPILED.add(type(model).kernel)
    t0 = time.perf_counter()
    model.drive(prescribed_motion(1, 3), PLANT_STEP)
    compile_drive = time.perf_counter() - t0
    t0 = time.perf_counter()
    simulate_open_loop(model, force_input(1, 3), MASS, PLANT_STEP)
    compile_plant = time.perf_counter() - t0
    rows = []
    for b in (1, batch):
        x = prescribed_motion(b, n)
        u = force_input(b, n)
        t_drive = best_time(lambda: model.drive(x if b > 1 else x[0], PLANT_STEP), repeats)
        t_plant = best_time(lambda: simulate_open_loop(model, u if b > 1 else u[0], MASS, PLANT_STEP), repeats)
        rows.append({"model": name, "elements": n_el, "batch": b,
                     "updates_per_s": n_el * b * (n - 1) / t_drive, "plant_10s_s": t_plant,
                     "compile_s": compile_drive + compile_plant if first_of_kernel else None})
    return rows


def markdown(rows: list[dict]) -> str:
    lines = ["| model | elements per run | runs (batch) | element-updates/s (prescribed motion) | "
             "10 s plant run at 10 kHz, wall time (s) | first call: numba compile / cache load (s) |",
             "|---|---:|---:|---:|---:|---:|"]
    for r in rows:
        compile_text = "same kernel as above" if r["compile_s"] is None else f"{r['compile_s']:.2f}"
        lines.append(f"| {r['model']} | {r['elements']} | {r['batch']} | {r['updates_per_s']:.3g} | "
                     f"{r['plant_10s_s']:.3g} | {compile_text} |")
    return "\n".join(lines)


def main(argv=None) -> list[dict]:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--batch", type=int, default=32)
    args = parser.parse_args(argv)
    rows = []
    for n_el in (4, 10):
        rows += bench_model("GMS", gms_model(n_el), args.batch, args.repeats)
    plant, reason = asperity_model()
    if plant is None:
        print(f"asperity plant skipped (not available: {reason})")
    else:
        rows += bench_model("asperity plant", plant, args.batch, max(1, args.repeats - 2))
    print(f"Machine: {platform.machine()}, Python {platform.python_version()}; best of {args.repeats} "
          f"(asperity: {max(1, args.repeats - 2)}); {DURATION:g} s at {1 / PLANT_STEP:g} Hz.\n")
    print(markdown(rows))
    print()
    single_gms = max(r["plant_10s_s"] for r in rows if r["model"] == "GMS" and r["batch"] == 1)
    print(f"target: single 10 s GMS run < {TARGET_GMS_SINGLE:g} s -> slowest measured {single_gms:.3g} s "
          f"({'met' if single_gms < TARGET_GMS_SINGLE else 'NOT met'})")
    if plant is not None:
        batch_asp = [r["plant_10s_s"] for r in rows if r["model"] == "asperity plant" and r["batch"] == args.batch]
        print(f"target: batch of {args.batch} 10 s asperity runs < {TARGET_ASPERITY_BATCH:g} s -> "
              f"{batch_asp[0]:.3g} s ({'met' if batch_asp[0] < TARGET_ASPERITY_BATCH else 'NOT met'})")
    return rows


if __name__ == "__main__":
    main()
