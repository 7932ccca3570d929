#!/usr/bin/env bash
# Create bench/.venv-rotorpy: a separate venv holding RotorPy 3.0.0, used only by
# bench/bench_plant.py (as a subprocess) for its RotorPy baseline. The project's
# own .venv never gets RotorPy. Re-run to rebuild; takes about half a minute.
#
#   bash bench/setup_rotorpy_venv.sh            # uses python3 from PATH
#   PYTHON=/usr/bin/python3.11 bash bench/setup_rotorpy_venv.sh
#
# Use the same CPython as the project's .venv so both sides of the comparison
# run on the same interpreter and numpy.
set -euo pipefail
here="$(cd -- "$(dirname -- "${BASH_SOURCE[0]}")" && pwd)"
venv="$here/.venv-rotorpy"
python="${PYTHON:-python3}"

rm -rf -- "$venv"
"$python" -m venv -- "$venv"
"$venv/bin/python" -m pip install --no-input --disable-pip-version-check -q -r "$here/requirements-rotorpy.txt"
"$venv/bin/python" -c 'from rotorpy.vehicles.multirotor import Multirotor; import importlib.metadata as m; print("rotorpy", m.version("rotorpy"), "ready in", __import__("sys").prefix)'
