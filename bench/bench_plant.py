"""Benchmark: one plant step (one RK4 step at 1 kHz) of quad_sim vs numpy and RotorPy baselines.

Run:  .venv/bin/python bench/bench_plant.py [--steps N] [--repeats R] [--no-rotorpy] [--baseline-rev REV]

Measures, best of R repeats of N steps each (median and min over the repeats):

- quadft ``Plant.step(commands, 1e-3)``: the full public call (command
  validation, thrust clip + fault inputs, one RK4 step of the 16-state model,
  yaw wrap, loss check, numpy copy of the 12-state returned);
- the same with two faults configured (fault states evaluated each sub-step);
- the same with the plant kernel off (``quad_sim.plant_kernel.ENABLED = False``: the
  clip, fault inputs, wrap and loss check in Python around the compiled RK4, the
  golden tests' readable path): what compiling the whole step buys;
- quadft kernel: the compiled RK4 step ``make_rk4_integrator(params)(x, u, 1e-3)``
  alone (what ``Plant.step`` integrates with), to show how much of
  ``Plant.step`` is API overhead;
- one simulator period, ``Simulation.sample`` + ``submit`` + ``advance`` (four RK4
  sub-steps at 250 Hz, sensor noise, envelope check: the plant's share of a harness
  sample), with the plant and sensor kernels on and off;
- the force-lag baseline: ``Plant.step`` and the kernel with the compiled kernel of
  ``--baseline-rev`` (default: the last revision whose rotors lagged in force,
  f' = (u - f) / tau), read from git into a temporary module: what the seed's
  rotor-speed lag (f = s^2, one square root per call and s |s| per stage) costs;
- quadft readable core: ``rk4_step(make_full_derivative(params), x, u, 1e-3)``
  in plain Python floats, the kernel's bit-for-bit reference, i.e. what the
  compiling buys;
- numpy baseline: the same 16-state derivative (rotor-speed lag) and RK4 written
  here with numpy arrays (vectorised), plus the same clip; checked against quadft
  to ~1e-12;
- RotorPy 3.0.0 ``Multirotor.step`` (hummingbird, cmd_motor_speeds, dt 1e-3,
  its default solve_ivp RK45 integrator) in ``bench/.venv-rotorpy`` as a
  subprocess (see setup_rotorpy_venv.sh); skipped with a message when absent.

Commands: hover m g / 4 on each rotor perturbed by +-0.5 % (16 seeded sets,
cycled); the state is reset to hover at the start of every repeat.
"""

from __future__ import annotations

import argparse
import gc
import importlib.util
import json
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

BENCH = Path(__file__).resolve().parent
sys.path.insert(0, str(BENCH))
from _quadft_path import ensure_importable  # noqa: E402

IMPORT_SOURCE = ensure_importable()

from quad_sim import plant_kernel  # noqa: E402
from quad_sim.dynamics import Plant, make_full_derivative, rk4_step  # noqa: E402
from quad_sim.faults import FaultSchedule  # noqa: E402
from quad_sim.params import VehicleParams  # noqa: E402
from quad_sim.rk4_kernel import make_rk4_integrator  # noqa: E402
from quad_sim.simulation import SimConfig, Simulation  # noqa: E402

DT = 1e-3
N_COMMAND_SETS = 16  # power of two: cycled with i & (N - 1)
ROTORPY_PYTHON = BENCH / ".venv-rotorpy" / "bin" / "python"
ROTORPY_INSTALL = "bash bench/setup_rotorpy_venv.sh  (creates bench/.venv-rotorpy with rotorpy==3.0.0)"
#: Last revision whose plant lagged the rotor force (f' = (u - f) / tau) instead of the speed.
FORCE_LAG_REV = "eeaa6dc"
KERNEL_PATH = "ros2_ws/src/quad_sim/quad_sim/rk4_kernel.py"


# -- numpy baseline -------------------------------------------------------------------


class NumpyPlant:
    """The quad_sim plant (eqs. 4.36-4.44 + rotor-speed lag, RK4) written the "obvious" numpy way.

    State is a float64 array of 16: [phi theta psi p q r x y z vx vy vz s1 s2 s3 s4], s the
    scaled rotor speeds (f = s^2, s' = (sqrt(u) - s) / tau). Healthy motors only (no fault
    inputs), like the quadft benchmark.
    """

    def __init__(self, params: VehicleParams) -> None:
        self.p = params
        self.inertia = np.array([params.inertia_xx, params.inertia_yy, params.inertia_zz])
        ixx, iyy, izz = self.inertia
        self.gyro = np.array([(izz - iyy) / ixx, (ixx - izz) / iyy, (iyy - ixx) / izz])
        arm, d = params.arm_length, params.yaw_moment_coefficient
        # torques = mix @ forces  (eq. 4.18): tau_p = L (f4 - f2), tau_q = L (f3 - f1), tau_r = d (f1 - f2 + f3 - f4)
        self.mix = np.array([[0.0, -arm, 0.0, arm], [-arm, 0.0, arm, 0.0], [d, -d, d, -d]])
        self.gravity = np.array([0.0, 0.0, -params.gravity])
        self.low, self.high = params.min_rotor_force, params.max_rotor_force
        self.x = np.zeros(16)

    def reset(self, forces: float) -> None:
        self.x = np.zeros(16)
        self.x[12:] = np.sqrt(forces)

    @property
    def forces(self) -> np.ndarray:
        return self.x[12:] * np.abs(self.x[12:])

    def derivative(self, x: np.ndarray, u: np.ndarray) -> np.ndarray:
        p = self.p
        phi, theta, psi = x[0:3]
        omega, v, s = x[3:6], x[9:12], x[12:16]
        f = s * np.abs(s)
        sf, cf = np.sin(phi), np.cos(phi)
        st, ct = np.sin(theta), np.cos(theta)
        sp, cp = np.sin(psi), np.cos(psi)
        euler_rates = np.array([[1.0, sf * st / ct, cf * st / ct], [0.0, cf, -sf], [0.0, sf / ct, cf / ct]])
        cross = np.array([omega[1] * omega[2], omega[0] * omega[2], omega[0] * omega[1]])
        omega_dot = (self.mix @ f - p.rotational_drag * omega) / self.inertia - self.gyro * cross
        z_body = np.array([cf * cp * st + sf * sp, cf * st * sp - cp * sf, ct * cf])  # third column of R
        v_dot = (np.sum(f) * z_body - p.translational_drag * v) / p.mass + self.gravity
        s_dot = (np.sqrt(u) - s) / p.rotor_time_constant
        return np.concatenate((euler_rates @ omega, omega_dot, v, v_dot, s_dot))

    def step(self, commands, dt: float) -> np.ndarray:
        u = np.clip(np.asarray(commands, dtype=float), self.low, self.high)
        x, f, h = self.x, self.derivative, dt
        k1 = f(x, u)
        k2 = f(x + 0.5 * h * k1, u)
        k3 = f(x + 0.5 * h * k2, u)
        k4 = f(x + h * k3, u)
        self.x = x + (h / 6.0) * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        return self.x[:12]


# -- timing ---------------------------------------------------------------------------


def time_loop(step_fn, reset_fn, commands, steps: int, repeats: int) -> list[float]:
    """µs per call of ``step_fn(commands[i & mask])`` for each of `repeats` runs (warm-up first)."""
    mask = len(commands) - 1
    reset_fn()
    for i in range(min(steps, 2000)):
        step_fn(commands[i & mask])
    out = []
    gc.disable()
    try:
        for _ in range(repeats):
            reset_fn()
            t0 = time.perf_counter()
            for i in range(steps):
                step_fn(commands[i & mask])
            out.append((time.perf_counter() - t0) / steps * 1e6)
    finally:
        gc.enable()
    return out


def readable_plant(params: VehicleParams, faults: FaultSchedule | None = None) -> Plant:
    """A plant built with :data:`quad_sim.plant_kernel.ENABLED` off (the readable path)."""
    plant_kernel.ENABLED = False
    try:
        return Plant(params, faults)
    finally:
        plant_kernel.ENABLED = True


def simulation_periods(compiled: bool):
    """(period, reset) for :func:`time_loop`: one ``sample``/``submit``/``advance`` of a fresh 250 Hz simulation per call."""
    holder = {}

    def reset():
        plant_kernel.ENABLED = compiled
        try:
            holder["sim"] = Simulation(SimConfig(duration_s=1e6))
        finally:
            plant_kernel.ENABLED = True

    def period(c):
        sim = holder["sim"]
        sample = sim.sample()
        sim.submit(sample.stamp_ns, c)
        sim.advance()

    return period, reset


def summary(us: list[float]) -> dict:
    return {"median": statistics.median(us), "min": min(us), "all": us}


def run_rotorpy(steps: int, repeats: int) -> dict | str:
    """RotorPy numbers from the bench venv, or a sentence saying why not."""
    if not ROTORPY_PYTHON.exists():
        return f"rotorpy not available: {ROTORPY_PYTHON.relative_to(BENCH.parent)} is missing; install with: {ROTORPY_INSTALL}"
    try:
        proc = subprocess.run(
            [str(ROTORPY_PYTHON), str(BENCH / "_rotorpy_worker.py"), str(steps), str(repeats)],
            capture_output=True,
            text=True,
            timeout=600,
            check=False,
        )
    except (OSError, subprocess.TimeoutExpired) as exc:
        return f"rotorpy not available: {exc}; reinstall with: {ROTORPY_INSTALL}"
    if proc.returncode != 0:
        tail = (proc.stderr or proc.stdout).strip().splitlines()[-3:]
        return f"rotorpy not available: worker failed ({' | '.join(tail)}); reinstall with: {ROTORPY_INSTALL}"
    return json.loads(proc.stdout.strip().splitlines()[-1])


def load_force_lag_kernel(rev: str, workdir: Path):
    """The compiled-kernel module of revision `rev` (git), or a sentence saying why not."""
    try:
        source = subprocess.run(["git", "-C", str(BENCH.parent), "show", f"{rev}:{KERNEL_PATH}"], capture_output=True, text=True, timeout=60, check=True).stdout
    except (OSError, subprocess.SubprocessError) as exc:
        return f"force-lag baseline not available: cannot read {KERNEL_PATH} at {rev} from git ({exc})"
    path = workdir / "rk4_kernel_force_lag.py"
    path.write_text(source)
    spec = importlib.util.spec_from_file_location("rk4_kernel_force_lag", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)  # compiles its kernel (~2 s; cached in workdir)
    return module


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--steps", type=int, default=20000, help="plant steps per repeat (quadft, numpy)")
    ap.add_argument("--repeats", type=int, default=7, help="repeats; best (min) and median reported")
    ap.add_argument("--rotorpy-steps", type=int, default=2000, help="steps per repeat for RotorPy (slower)")
    ap.add_argument("--rotorpy-repeats", type=int, default=5)
    ap.add_argument("--no-rotorpy", action="store_true", help="skip the RotorPy subprocess")
    ap.add_argument("--baseline-rev", default=FORCE_LAG_REV, help=f"git revision of the force-lag kernel baseline (default {FORCE_LAG_REV}); 'none' skips it")
    ap.add_argument("--json", type=Path, help="also write the results here")
    args = ap.parse_args()

    params = VehicleParams()
    hover = params.hover_force
    rng = np.random.default_rng(1)
    # Plain Python floats: np.float64 scalars leaking into the float core make it ~2x slower.
    commands = [tuple(float(v) for v in hover * (1.0 + 0.005 * rng.uniform(-1.0, 1.0, 4))) for _ in range(N_COMMAND_SETS)]
    commands_np = [np.array(c) for c in commands]

    # Equivalence check of the numpy baseline against quadft (same model, same inputs).
    plant, ref = Plant(params), NumpyPlant(params)
    plant.reset()
    ref.reset(hover)
    for i in range(2000):
        a = plant.step(commands[i % N_COMMAND_SETS], DT)
        b = ref.step(commands_np[i % N_COMMAND_SETS], DT)
    max_dev = float(np.max(np.abs(np.r_[a - b, plant.rotor_forces - ref.forces])))

    # 1. quadft Plant.step (public API).
    plant = Plant(params)
    quadft = summary(time_loop(lambda c: plant.step(c, DT), plant.reset, commands, args.steps, args.repeats))

    # 1b. the same with a fault schedule configured (fault states evaluated every sub-step):
    # a constant 0.1 % loss of effectiveness on M1 and a loss of motor on M3 scheduled after the run.
    faults = FaultSchedule.from_config(
        [
            {"type": "loss_of_effectiveness", "motor": 1, "profile": {"constant": 0.999}},
            {"type": "loss_of_motor", "motor": 3, "intervals": [[1000.0, 2000.0]]},
        ]
    )
    fplant = Plant(params, faults)
    faulted = summary(time_loop(lambda c: fplant.step(c, DT), fplant.reset, commands, args.steps, args.repeats))

    # 1c. the plant kernel off: the readable step around the compiled RK4.
    rplant = readable_plant(params)
    readable = summary(time_loop(lambda c: rplant.step(c, DT), rplant.reset, commands, args.steps, args.repeats))

    # 1d. one simulator period (4 sub-steps), kernels on and off; 5000 periods (20 s) per repeat, hover +-0.5 % stays upright.
    periods = min(args.steps, 5000)
    sim_compiled = summary(time_loop(*simulation_periods(True), commands, periods, args.repeats))
    sim_readable = summary(time_loop(*simulation_periods(False), commands, periods, args.repeats))

    # 2. quadft core: rk4_step on the full derivative, plain floats (no validation, clip, faults, numpy copy).
    deriv = make_full_derivative(params)
    core_state = {"x": [0.0] * 12 + [hover] * 4}

    def core_step(c):
        core_state["x"] = rk4_step(deriv, core_state["x"], c, DT)

    def core_reset():
        core_state["x"] = [0.0] * 12 + [hover] * 4

    core = summary(time_loop(core_step, core_reset, commands, args.steps, args.repeats))

    # 2b. the compiled kernel Plant.step integrates with (same arithmetic as 2, bit for bit).
    integrate = make_rk4_integrator(params)

    def kernel_step(c):
        core_state["x"] = integrate(core_state["x"], c, DT)

    kernel = summary(time_loop(kernel_step, core_reset, commands, args.steps, args.repeats))

    # 2c. the force-lag baseline: the same Plant.step and kernel loop with the kernel of --baseline-rev.
    workdir = tempfile.TemporaryDirectory(prefix="bench_plant_")
    old = "force-lag baseline skipped (--baseline-rev none)" if args.baseline_rev == "none" else load_force_lag_kernel(args.baseline_rev, Path(workdir.name))
    if isinstance(old, str):
        force_lag = force_lag_kernel = None
    else:
        oplant = readable_plant(params)  # the readable step integrates with self._integrate, the old kernel here
        oplant._integrate = old.make_rk4_integrator(params)

        def old_reset():  # hover; the last four states of the old kernel are forces, not speeds
            oplant.reset()
            oplant._buffer[12:16] = hover

        force_lag = summary(time_loop(lambda c: oplant.step(c, DT), old_reset, commands, args.steps, args.repeats))
        old_integrate = old.make_rk4_integrator(params)

        def old_kernel_step(c):
            core_state["x"] = old_integrate(core_state["x"], c, DT)

        force_lag_kernel = summary(time_loop(old_kernel_step, core_reset, commands, args.steps, args.repeats))

    # 3. numpy baseline.
    nplant = NumpyPlant(params)
    numpy_res = summary(time_loop(lambda c: nplant.step(c, DT), lambda: nplant.reset(hover), commands_np, args.steps, args.repeats))

    # 4. RotorPy.
    rotorpy = None if args.no_rotorpy else run_rotorpy(args.rotorpy_steps, args.rotorpy_repeats)

    q = quadft["min"]
    print(f"bench_plant: Python {platform.python_version()}, numpy {np.__version__}, quad_sim from {IMPORT_SOURCE}")
    print(f"  {args.steps} steps x {args.repeats} repeats, dt = {DT} s (one RK4 step per call), hover +-0.5 % commands")
    print(f"  numpy baseline vs quadft after 2000 steps: max |difference| = {max_dev:.2e}")
    print()
    print(f"  {'implementation':<44} {'min µs/step':>12} {'median':>10}")
    rows = [
        ("quadft Plant.step (public API)", quadft),
        ("quadft Plant.step, 2 faults configured", faulted),
        ("quadft Plant.step, plant kernel off", readable),
        ("quadft kernel (compiled RK4 step)", kernel),
        *(
            ()
            if force_lag is None
            else (
                (f"Plant.step, force-lag kernel of {args.baseline_rev}", force_lag),
                (f"force-lag kernel of {args.baseline_rev}", force_lag_kernel),
            )
        ),
        ("quadft readable rk4_step + full_derivative", core),
        ("Simulation period (4 sub-steps), kernels on", sim_compiled),
        ("Simulation period, kernels off", sim_readable),
        ("numpy baseline (vectorised, this file)", numpy_res),
    ]
    if isinstance(rotorpy, dict):
        rows.append((f"RotorPy {rotorpy['rotorpy_version']} Multirotor.step (RK45)", summary(rotorpy["step_us"])))
        rows.append(("RotorPy one _s_dot_fn derivative call", summary(rotorpy["deriv_us"])))
    for name, res in rows:
        print(f"  {name:<44} {res['min']:>12.2f} {res['median']:>10.2f}")
    print()
    print(f"  target  quadft Plant.step <= 30 µs           : {q:.2f} µs -> {'MET' if q <= 30 else 'NOT MET'}")
    print(f"  Plant.step / kernel                          : {q / kernel['min']:.2f}  (API overhead per call {q - kernel['min']:.2f} µs)")
    print(f"  readable rk4_step / kernel                   : {core['min'] / kernel['min']:.1f}  (what compiling buys)")
    print(f"  Plant.step kernel off / on                   : {readable['min'] / q:.2f}  (what the plant kernel buys)")
    print(
        f"  Simulation period kernels off / on           : {sim_readable['min'] / sim_compiled['min']:.2f}  "
        f"({sim_compiled['min']:.2f} µs per 4 ms period: {4000.0 / sim_compiled['min']:.0f}x real time for the plant alone)"
    )
    if force_lag is None:
        print(f"  {old}")
    else:
        print(f"  speed lag / force lag, Plant.step            : {q / force_lag['min']:.2f}  (kernel alone {kernel['min'] / force_lag_kernel['min']:.2f})")
    print(f"  ratio   numpy_us / quadft_us                 : {numpy_res['min'] / q:.2f}")
    print(f"  ratio   numpy_us / quadft_readable_us        : {numpy_res['min'] / core['min']:.2f}")
    if isinstance(rotorpy, dict):
        r = min(rotorpy["step_us"])
        print(f"  ratio   rotorpy_us / quadft_us               : {r / q:.1f}  (target >= 10 -> {'MET' if r / q >= 10 else 'NOT MET'})")
        print(
            f"  RotorPy evaluates its derivative {rotorpy['nfev_per_step']:.1f} times per step (solve_ivp RK45); "
            f"an RK4-equivalent 4 x derivative = {4 * min(rotorpy['deriv_us']):.1f} µs -> ratio {4 * min(rotorpy['deriv_us']) / q:.1f}"
        )
        print(
            f"  (RotorPy ran in bench/.venv-rotorpy: Python {rotorpy['python']}, numpy {rotorpy['numpy_version']}, "
            f"scipy {rotorpy['scipy_version']}; {rotorpy['steps']} steps x {len(rotorpy['step_us'])} repeats)"
        )
    elif rotorpy is not None:
        print(f"  {rotorpy}")
    if args.json:
        args.json.write_text(
            json.dumps(
                {
                    "quadft": quadft,
                    "faulted": faulted,
                    "readable": readable,
                    "simulation_period": sim_compiled,
                    "simulation_period_readable": sim_readable,
                    "kernel": kernel,
                    "core": core,
                    "numpy": numpy_res,
                    "rotorpy": rotorpy,
                    "force_lag": force_lag,
                    "force_lag_kernel": force_lag_kernel,
                    "max_dev": max_dev,
                },
                indent=2,
            )
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
