"""Gain files: one YAML per design, with provenance and certificates; sealed, and validated on load.

Layout (``format: quadft-gains/2``)::

    format, digest (sha256 of everything else), name, kind, description,
    generated (date the content last changed)
    model:        {name, args, vehicle: {VehicleParams}, modes, matrices: {mode: {a, b, c, d}}}
    controllers:  {mode: {a, b, c, d, dt}}          continuous-time design
    discrete_controllers: {mode: {...}}            as flown at the control rate (settings.discretisation)
    achieved / seed_reference: {quantity: value}
    certificates: {key: matrix or number}   (``[<theorem>_]lyapunov/<mode>`` keys are SPD matrices)
    settings:     everything that determined the result
    solver:       name, versions, tolerances, status
    provenance:   package versions

Floats are written with ``repr`` (shortest exact round trip), so an unchanged
design rewrites its file byte for byte; :func:`write_gain_file` leaves a file
untouched when only the date would change.

The ``digest`` is ``sha256:`` and the SHA-256 of :func:`canonical_bytes` of the
document without it (JSON, sorted keys, no spaces, floats by ``repr``): any edit,
truncation or removal of the digest is refused on load. It is an integrity seal,
not a signature (anyone can re-seal an edited file), so loading also re-checks
what an edit would break.

Loading re-checks, and refuses with :class:`GainFileError` (one line) naming the
file, the key and what was expected: the digest, structure, shapes, finiteness,
symmetric positive definite Lyapunov matrices, that the stored model is the one
the plant code gives for the stored vehicle and model arguments, that the
discrete controllers are the recorded discretisation of the continuous ones
(:func:`~quad_control.gains.discretisation.verify_discretisation`), that a
per-motor variant ``<design>_m<k>`` is designed for motor k, and closed-loop
stability / the design's certificate via its registered verifier.

Files are parsed with libyaml (``yaml.CSafeLoader``, in the pinned PyYAML wheel)
when it is available: about 8x faster than the pure-Python ``SafeLoader``,
which it replaces transparently (``bench/bench_gain_load.py``).
"""

from __future__ import annotations

import datetime
import hashlib
import importlib.metadata
import json
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from quad_control.gains.design import Design, DesignKind, StateSpace
from quad_control.gains.matrix_checks import is_pd
from quad_control.gains.models import MODELS, build_model
from quad_sim.errors import ParameterError
from quad_sim.params import VehicleParams

FORMAT = "quadft-gains/2"
DIGEST_KEY = "digest"
DIGEST_PREFIX = "sha256:"
_MODEL_RTOL = 1e-6  # stored vs re-derived model matrices (Jacobians are accurate to ~1e-9)
_LOADER = getattr(yaml, "CSafeLoader", yaml.SafeLoader)  # libyaml when the wheel has it (PyYAML 6.0.4 does)


class GainFileError(ValueError):
    """A gain file is unreadable, malformed, inconsistent with its model, or not certified.

    The message is always one line (whitespace runs, newlines included, become one space).
    """

    def __init__(self, message: str) -> None:
        super().__init__(" ".join(str(message).split()))


def parse_yaml(text: str) -> Any:
    """YAML text -> builtins, with libyaml when available (same result as ``yaml.safe_load``)."""
    return yaml.load(text, Loader=_LOADER)  # noqa: S506 - a safe loader (CSafeLoader or SafeLoader)


def canonical_bytes(document: Mapping[str, Any]) -> bytes:
    """The serialisation the digest is taken of: `document` without its digest, as compact sorted JSON (UTF-8).

    Floats are written by ``repr`` (exact), so the bytes are a function of the values
    only, not of the YAML layout.
    """
    body = {k: v for k, v in document.items() if k != DIGEST_KEY}
    return json.dumps(body, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=True).encode("utf-8")


def content_digest(document: Mapping[str, Any]) -> str:
    """``sha256:<hex>`` of :func:`canonical_bytes`."""
    return DIGEST_PREFIX + hashlib.sha256(canonical_bytes(document)).hexdigest()


def sealed(document: Mapping[str, Any]) -> dict[str, Any]:
    """`document` with its ``digest`` (placed right after ``format``), for :func:`dump`."""
    body = {k: v for k, v in document.items() if k != DIGEST_KEY}
    out: dict[str, Any] = {}
    for key, value in body.items():
        out[key] = value
        if key == "format":
            out[DIGEST_KEY] = content_digest(body)
    if DIGEST_KEY not in out:
        out = {DIGEST_KEY: content_digest(body), **out}
    return out


# --- writing ---------------------------------------------------------------------------


class _Dumper(yaml.SafeDumper):
    """Block style for mappings, flow style for numeric rows, exact floats."""


def _represent_float(dumper: yaml.SafeDumper, value: float) -> yaml.Node:
    if math.isnan(value):
        text = ".nan"
    elif math.isinf(value):
        text = ".inf" if value > 0 else "-.inf"
    else:
        text = repr(value)
        if "." not in text and "e" not in text:
            text += ".0"
    return dumper.represent_scalar("tag:yaml.org,2002:float", text)


def _represent_list(dumper: yaml.SafeDumper, value: list[Any]) -> yaml.Node:
    flow = all(isinstance(v, (int, float, str, bool)) for v in value)
    return dumper.represent_sequence("tag:yaml.org,2002:seq", value, flow_style=flow)


_Dumper.add_representer(float, _represent_float)
_Dumper.add_representer(list, _represent_list)


def _plain(value: Any) -> Any:
    """numpy / tuples / enums / mapping proxies -> YAML-safe builtins."""
    if isinstance(value, np.ndarray):
        return _plain(value.tolist())
    if isinstance(value, (np.floating, float)):
        return float(value)
    if isinstance(value, (np.integer,)):
        return int(value)
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if hasattr(value, "value") and hasattr(type(value), "__members__"):
        return value.value
    return value


def _ss(system: StateSpace) -> dict[str, Any]:
    return {"a": system.a, "b": system.b, "c": system.c, "d": system.d, "dt": system.dt}


def _versions() -> dict[str, str]:
    names = ("quad_control", "quad_sim", "numpy", "scipy", "control", "cvxpy", "clarabel", "slycot")
    out = {}
    for name in names:
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = "not installed"
    return out


def design_document(design: Design, params: VehicleParams, generated: str) -> dict[str, Any]:
    """The YAML document of `design` (plain builtins)."""
    modeset = build_model(design.model, params, **design.model_args)
    if tuple(modeset.modes) != tuple(design.modes):
        raise ValueError(f"design {design.name}: modes {design.modes} do not match model {design.model} modes {modeset.modes}")
    doc = {
        "format": FORMAT,
        "name": design.name,
        "kind": design.kind.value,
        "description": design.description,
        "generated": generated,
        "model": {
            "name": design.model,
            "args": dict(design.model_args),
            "vehicle": params.to_mapping(),
            "modes": list(design.modes),
            "states": list(modeset.models[0].states),
            "inputs": list(modeset.models[0].inputs),
            "outputs": list(modeset.models[0].outputs),
            "matrices": {m: {"a": lm.a, "b": lm.b, "c": lm.c, "d": lm.d} for m, lm in zip(modeset.modes, modeset.models)},
        },
        "controllers": {m: _ss(design.controllers[m]) for m in design.modes},
        "discrete_controllers": {m: _ss(c) for m, c in design.discrete_controllers.items()},
        "achieved": dict(design.achieved),
        "seed_reference": dict(design.seed_reference),
        "certificates": dict(design.certificates),
        "settings": dict(design.settings),
        "solver": dict(design.solver),
        "provenance": _versions(),
    }
    # Seal what a loader will read back (the YAML round trip of the plain document).
    return sealed(parse_yaml(dump(_plain(doc))))


def dump(document: Mapping[str, Any]) -> str:
    """YAML text of a gain document (stable key order as built)."""
    return yaml.dump(document, Dumper=_Dumper, sort_keys=False, allow_unicode=True, width=120)


def write_gain_file(design: Design, params: VehicleParams, path: str | Path, today: str | None = None) -> bool:
    """Write `design` to `path`; returns True if the file changed.

    When the existing file differs only by its ``generated`` date, it is left
    untouched, so regenerating unchanged inputs keeps every file byte for byte.
    """
    path = Path(path)
    today = today or datetime.date.today().isoformat()
    new = design_document(design, params, today)
    if path.exists():
        try:
            old = parse_yaml(path.read_text())
        except (OSError, yaml.YAMLError):
            old = None
        if isinstance(old, dict) and old.get(DIGEST_KEY) == content_digest(old) and _undated(old) == _undated(new):
            return False
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(dump(new))
    return True


def _undated(document: Mapping[str, Any]) -> dict[str, Any]:
    return {k: v for k, v in document.items() if k not in ("generated", DIGEST_KEY)}


# --- loading ---------------------------------------------------------------------------


def _get(doc: Mapping[str, Any], key: str, where: str, kind: type | tuple[type, ...] = (dict,)) -> Any:
    if not isinstance(doc, Mapping) or key not in doc:
        raise GainFileError(f"{where}: missing key '{key}'")
    value = doc[key]
    if not isinstance(value, kind):
        names = kind.__name__ if isinstance(kind, type) else " or ".join(k.__name__ for k in kind)
        raise GainFileError(f"{where}.{key}: expected {names}, got {type(value).__name__}")
    return value


def _matrix(value: Any, where: str, shape: tuple[int, int] | None = None) -> np.ndarray:
    try:
        m = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise GainFileError(f"{where}: expected a numeric matrix, got {value!r:.60}") from None
    if m.ndim == 1 and m.size == 0:
        m = m.reshape(0, 0)
    if m.ndim != 2:
        raise GainFileError(f"{where}: expected a 2-D matrix (list of rows), got {m.ndim}-D")
    if shape is not None and m.shape != shape and not (m.size == 0 and 0 in shape):
        raise GainFileError(f"{where}: expected shape {shape}, got {m.shape}")
    if not np.all(np.isfinite(m)):
        raise GainFileError(f"{where}: non-finite entries")
    return m.reshape(shape) if shape is not None and m.size == 0 else m


def _controller(doc: Any, where: str) -> StateSpace:
    if not isinstance(doc, Mapping):
        raise GainFileError(f"{where}: expected a mapping with a, b, c, d, dt")
    d = _matrix(_get(doc, "d", where, list), f"{where}.d")
    n_out, n_in = d.shape
    a = _matrix(_get(doc, "a", where, list), f"{where}.a")
    n = a.shape[0]
    if a.shape != (n, n):
        raise GainFileError(f"{where}.a: expected a square matrix, got {a.shape}")
    b = _matrix(_get(doc, "b", where, list), f"{where}.b", (n, n_in))
    c = _matrix(_get(doc, "c", where, list), f"{where}.c", (n_out, n))
    dt = doc.get("dt")
    if dt is not None and not (isinstance(dt, (int, float)) and not isinstance(dt, bool) and dt > 0):
        raise GainFileError(f"{where}.dt: expected null (continuous) or a sample time > 0 s, got {dt!r}")
    return StateSpace(a, b, c, d, dt)


def is_lyapunov_key(key: str) -> bool:
    """Certificate keys naming a Lyapunov matrix: ``lyapunov/<mode>``, ``<theorem>_lyapunov/<mode>``."""
    return "/" in key and key.split("/", 1)[0].endswith("lyapunov")


def _certificate_value(value: Any, where: str) -> Any:
    if isinstance(value, (int, float)) and not isinstance(value, bool):
        if not math.isfinite(value):
            raise GainFileError(f"{where}: expected a finite number, got {value!r}")
        return float(value)
    if isinstance(value, list):
        return _matrix(value, where)
    return value


#: Designs loaded in this process, by (resolved path, mtime, size, content hash, vehicle); at most
#: :data:`_CACHE_SIZE`, the oldest dropped first. A campaign builds every flight's controller (and
#: validates every flight) from the same few files: each is parsed and re-certified once.
_CACHE: dict[tuple[str, int, int, bytes, VehicleParams | None], Design] = {}
_CACHE_SIZE = 256


def load_gain_file(path: str | Path, params: VehicleParams | None = None) -> Design:
    """Load, validate and re-certify a gain file (once per process and content: later calls return the same Design).

    The result is cached under the file's resolved path, modification time, size and
    content hash and `params`: any change of the file (an edit, a rewrite by ``quad
    synth``, a tampered byte) loads and checks it anew. A file that fails its checks is
    never cached. The Design is immutable (read-only arrays, read-only mappings); its
    nested settings are shared by every caller and must not be modified.

    Parameters
    ----------
    path : path-like
        The YAML file.
    params : VehicleParams, optional
        When given, the file must have been designed for exactly these parameters.

    Raises
    ------
    GainFileError
        With the file, the key and what was expected.
    """
    path = Path(path)
    try:
        stat, text = path.stat(), path.read_text()
    except (OSError, ValueError):  # unreadable: the loader names the problem
        return _load_gain_file(path, params)
    key = (str(path.resolve()), stat.st_mtime_ns, stat.st_size, hashlib.sha256(text.encode("utf-8", "surrogatepass")).digest(), params)
    design = _CACHE.get(key)
    if design is None:
        design = _load_gain_file(path, params, text)
        for value in design.certificates.values():
            if isinstance(value, np.ndarray):
                value.setflags(write=False)
        if len(_CACHE) >= _CACHE_SIZE:
            del _CACHE[next(iter(_CACHE))]
        _CACHE[key] = design
    return design


def _load_gain_file(path: Path, params: VehicleParams | None, text: str | None = None) -> Design:
    """:func:`load_gain_file` without the cache; `text` is the file's content when already read."""
    where = str(path)
    doc = read_gain_document(path, text)
    try:
        kind = DesignKind(_get(doc, "kind", where, str))
    except ValueError:
        raise GainFileError(f"{where}: key 'kind' = {doc['kind']!r}: expected one of {[k.value for k in DesignKind]}") from None
    model_doc = _get(doc, "model", where)
    model_name = _get(model_doc, "name", f"{where}: model", str)
    if model_name not in MODELS:
        raise GainFileError(f"{where}: model.name = {model_name!r}: expected one of {sorted(MODELS)}")
    try:
        vehicle = VehicleParams.from_mapping(_get(model_doc, "vehicle", f"{where}: model"), source=f"{where}: model.vehicle")
    except ParameterError as exc:
        raise GainFileError(str(exc)) from None
    if params is not None and vehicle != params:
        diff = {k: (v, params.to_mapping()[k]) for k, v in vehicle.to_mapping().items() if v != params.to_mapping()[k]}
        raise GainFileError(f"{where}: model.vehicle was designed for other parameters (file, expected): {diff}")
    args = _get(model_doc, "args", f"{where}: model")
    try:
        modeset = build_model(model_name, vehicle, **args)
    except (TypeError, ValueError) as exc:
        raise GainFileError(f"{where}: model.args {args!r} invalid for model '{model_name}': {exc}") from None
    modes = tuple(_get(model_doc, "modes", f"{where}: model", list))
    if modes != modeset.modes:
        raise GainFileError(f"{where}: model.modes = {list(modes)}: model '{model_name}' has modes {list(modeset.modes)}")
    stored = _get(model_doc, "matrices", f"{where}: model")
    for mode, lm in zip(modeset.modes, modeset.models):
        for key in "abcd":
            key_where = f"{where}: model.matrices.{mode}.{key}"
            m = _matrix(_get(_get(stored, mode, f"{where}: model.matrices"), key, f"{where}: model.matrices.{mode}", list), key_where, getattr(lm, key).shape)
            if not np.allclose(m, getattr(lm, key), rtol=_MODEL_RTOL, atol=_MODEL_RTOL):
                raise GainFileError(
                    f"{key_where}: does not match the plant code's model '{model_name}' for the stored vehicle and args "
                    f"(max difference {np.abs(m - getattr(lm, key)).max():.3g}); the file is stale or edited"
                )
    controllers_doc = _get(doc, "controllers", where)
    controllers = {mode: _controller(_get(controllers_doc, mode, f"{where}: controllers"), f"{where}: controllers.{mode}") for mode in modes}
    discrete_doc = doc.get("discrete_controllers") or {}
    discrete = {mode: _controller(sub, f"{where}: discrete_controllers.{mode}") for mode, sub in discrete_doc.items()}
    certificates = {}
    for key, value in (doc.get("certificates") or {}).items():
        cert = _certificate_value(value, f"{where}: certificates.{key}")
        if is_lyapunov_key(key) and not (isinstance(cert, np.ndarray) and is_pd(cert)):
            raise GainFileError(f"{where}: certificates.{key}: expected a symmetric positive definite matrix")
        certificates[key] = cert
    try:
        design = Design(
            name=_get(doc, "name", where, str),
            kind=kind,
            description=str(doc.get("description", "")),
            model=model_name,
            model_args=args,
            modes=modes,
            controllers=controllers,
            discrete_controllers=discrete,
            achieved=doc.get("achieved") or {},
            seed_reference=doc.get("seed_reference") or {},
            certificates=certificates,
            settings=doc.get("settings") or {},
            solver=doc.get("solver") or {},
        )
    except ValueError as exc:
        raise GainFileError(f"{where}: {exc}") from None
    if design.name != path.stem:
        raise GainFileError(f"{where}: name = {design.name!r} differs from the file name '{path.stem}'")
    from quad_control.gains.discretisation import verify_discretisation
    from quad_control.gains.registry import base_design, verifier_for

    _, motor = base_design(design.name)
    if motor is not None and args.get("faulty_motor") != motor:
        raise GainFileError(f"{where}: model.args.faulty_motor = {args.get('faulty_motor')!r}: the per-motor design '{design.name}' is for motor {motor}")

    try:
        verify_discretisation(design)
    except ValueError as exc:
        raise GainFileError(f"{where}: {exc}") from None
    try:
        verifier_for(design)(design, modeset)
    except ValueError as exc:
        raise GainFileError(f"{where}: certificate check failed: {exc}") from None
    return design


def read_gain_document(path: str | Path, text: str | None = None) -> dict[str, Any]:
    """Read a gain file's YAML and check its format and digest (nothing else); the raw document.

    `text`, when given, is the file's content already read (`path` then only names it).

    Raises
    ------
    GainFileError
        Unreadable, not YAML, not a mapping, another format, or a missing or wrong digest.
    """
    path = Path(path)
    where = str(path)
    try:
        doc = parse_yaml(path.read_text() if text is None else text)
    except OSError as exc:
        raise GainFileError(f"{where}: cannot read gain file: {exc.strerror}") from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        at = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(exc, "problem", None) or str(exc)
        raise GainFileError(f"{where}: not valid YAML ({problem}{at}): the file is truncated or edited; regenerate it with `quad synth`") from None
    if not isinstance(doc, Mapping) or doc.get("format") != FORMAT:
        found = doc.get("format") if isinstance(doc, Mapping) else type(doc).__name__
        raise GainFileError(f"{where}: key 'format' = {found!r}: expected '{FORMAT}' (regenerate the file with `quad synth`)")
    stored = doc.get(DIGEST_KEY)
    if stored is None:
        raise GainFileError(f"{where}: missing key '{DIGEST_KEY}': the file was not sealed by `quad synth` (or its digest was removed)")
    try:
        actual = content_digest(doc)
    except (TypeError, ValueError) as exc:
        raise GainFileError(f"{where}: content cannot be serialised for its digest ({exc})") from None
    if stored != actual:
        raise GainFileError(
            f"{where}: key '{DIGEST_KEY}' = {str(stored)[:23]!r}... does not match the content ({actual[:23]}...): "
            "the file was edited or truncated; regenerate it with `quad synth`"
        )
    return dict(doc)
