"""RotorPy half of bench_plant.py; runs inside bench/.venv-rotorpy (see setup_rotorpy_venv.sh).

Times ``rotorpy.vehicles.multirotor.Multirotor.step`` with the default
hummingbird parameters, ``control_abstraction='cmd_motor_speeds'`` (the one that
takes motor speeds), default integrator (``scipy.integrate.solve_ivp`` RK45),
default aero model, dt = 1e-3 s, hover motor speeds perturbed by +-0.5 %.

Usage: python _rotorpy_worker.py STEPS REPEATS  -> one JSON object on stdout.
Imports nothing from quadft.
"""

from __future__ import annotations

import gc
import json
import sys
import time

import numpy as np
import rotorpy
from rotorpy.vehicles.hummingbird_params import quad_params
from rotorpy.vehicles.multirotor import Multirotor

DT = 1e-3
N_COMMAND_SETS = 16  # power of two: index with i & (N - 1)


def hover_state(omega_hover: float) -> dict:
    return {
        "x": np.zeros(3),
        "v": np.zeros(3),
        "q": np.array([0.0, 0.0, 0.0, 1.0]),
        "w": np.zeros(3),
        "wind": np.zeros(3),
        "rotor_speeds": np.full(4, omega_hover),
    }


def main() -> None:
    steps, repeats = int(sys.argv[1]), int(sys.argv[2])
    omega_hover = float(np.sqrt(quad_params["mass"] * 9.81 / 4.0 / quad_params["k_eta"]))  # rad/s
    rng = np.random.default_rng(1)
    controls = [{"cmd_motor_speeds": omega_hover * (1.0 + 0.005 * rng.uniform(-1.0, 1.0, 4))} for _ in range(N_COMMAND_SETS)]
    vehicle = Multirotor(quad_params, initial_state=hover_state(omega_hover), control_abstraction="cmd_motor_speeds")
    mask = N_COMMAND_SETS - 1

    # Derivative evaluations per step (untimed pass with a counting wrapper).
    calls = 0
    inner = vehicle._s_dot_fn

    def counting(t, s, cmd):
        nonlocal calls
        calls += 1
        return inner(t, s, cmd)

    vehicle._s_dot_fn = counting
    state = hover_state(omega_hover)
    count_steps = 500
    for i in range(count_steps):
        state = vehicle.step(state, controls[i & mask], DT)
    del vehicle._s_dot_fn
    nfev_per_step = calls / count_steps

    # Warm-up, then best-of-N timed repeats of `steps` steps from hover.
    state = hover_state(omega_hover)
    for i in range(min(steps, 500)):
        state = vehicle.step(state, controls[i & mask], DT)
    per_step_us = []
    gc.disable()
    try:
        for _ in range(repeats):
            state = hover_state(omega_hover)
            step = vehicle.step
            t0 = time.perf_counter()
            for i in range(steps):
                state = step(state, controls[i & mask], DT)
            per_step_us.append((time.perf_counter() - t0) / steps * 1e6)
        # One derivative evaluation alone (what an RK4 step would call 4 times).
        s = Multirotor._pack_state(state)
        cmd = controls[0]["cmd_motor_speeds"]
        n_deriv = steps
        deriv_us = []
        for _ in range(repeats):
            t0 = time.perf_counter()
            for _ in range(n_deriv):
                vehicle._s_dot_fn(0.0, s, cmd)
            deriv_us.append((time.perf_counter() - t0) / n_deriv * 1e6)
    finally:
        gc.enable()
    if not all(np.all(np.isfinite(v)) for v in state.values()):
        raise SystemExit(f"rotorpy run diverged: {state}")
    print(
        json.dumps(
            {
                "rotorpy_version": getattr(rotorpy, "__version__", None) or _dist_version("rotorpy"),
                "numpy_version": np.__version__,
                "scipy_version": _dist_version("scipy"),
                "python": sys.version.split()[0],
                "steps": steps,
                "step_us": per_step_us,
                "nfev_per_step": nfev_per_step,
                "deriv_us": deriv_us,
                "final_position": state["x"].tolist(),
            }
        )
    )


def _dist_version(name: str) -> str | None:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(name)
    except PackageNotFoundError:
        return None


if __name__ == "__main__":
    main()
