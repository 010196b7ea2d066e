"""Many simulations and dynamics samples at once: in this process, or on a Ray cluster.

    from armdyn import sweep
    results = sweep.simulate_many("ur5", cases, duration=2.0, dt=1e-3, integrator="rk4",
                                  backend="ray", address=None, num_cpus=None, out_dir=None)
    paths = sweep.sample_dynamics("panda", n=10_000_000, seed=1, backend="ray", out_dir="data/")

`backend="serial"` runs everything in this process, one case after the other (the reference);
`backend="ray"` runs the same functions as Ray tasks (`pip install "./python[ray]"`), on this
machine or on a cluster, with the same results bit for bit. What a task receives is the model
spec string (a built-in name or a path that every node can read), plain numbers and lists;
it loads the model itself (once per worker process).

Ray: when no Ray runtime is up in this process, the first call runs `ray.init(address)`:
`address=None` starts a local one (with `num_cpus` CPUs, default all), `"auto"` joins the
cluster this machine belongs to, `"ray://head:10001"` connects to a remote one. A runtime that
is already up (your own `ray.init(...)`) is used as it is. Each task asks for one CPU; at most
`num_cpus` of them run at once (default: every CPU of the runtime). A task whose worker dies
(killed, out of memory, node lost) is run again, up to `max_retries` times; results are
collected per task, so a retried task is neither lost nor counted twice, and files are written
under a temporary name and renamed, so a killed attempt leaves no half-written file behind.
Trajectories and shards under `out_dir` are written by the tasks themselves: on a cluster,
`out_dir` must be a folder every node sees (a shared file system) or a URI that pyarrow writes
to (`s3://bucket/prefix`, `gs://...`).

Parquet files need pyarrow (part of the `ray` extra, or `pip install "./python[parquet]"`).
"""

from __future__ import annotations

import math
import os
import sys
import time
import uuid
from collections.abc import Mapping
from typing import Any, Callable, Dict, List, Optional, Sequence

import numpy as np

from ._armdyn import Model, SimulationError, load

__all__ = [
    "simulate_many", "sample_dynamics", "BACKENDS", "CASE_KEYS", "SIMULATE_KEYS", "MODEL_KEYS", "TASK_SECONDS",
    "TASKS_PER_CPU",
]

#: The keyword arguments of `Model.simulate` that a case may give.
SIMULATE_KEYS = (
    "duration", "dt", "integrator", "q0", "qd0", "tau", "tau_file", "controller", "setpoint",
    "kp", "kd", "amplitude", "frequency", "phase", "reference_file", "torque_limits", "max_tau",
    "friction", "joint_limits", "atol", "rtol", "max_state",
)
#: Changes of the model that a case may give (see `simulate_many`).
MODEL_KEYS = ("gravity", "payload", "friction_scale", "controller_model")
#: Every key a case may have.
CASE_KEYS = SIMULATE_KEYS + MODEL_KEYS

PAYLOAD_KEYS = ("mass", "com", "inertia", "frame")
JOINT_VECTOR_KEYS = ("q0", "qd0", "tau", "setpoint")
PER_JOINT_KEYS = ("kp", "kd", "amplitude", "frequency", "phase", "max_tau", "friction_scale")
NAMES = {
    "integrator": ("euler", "semi-implicit-euler", "rk4", "dopri5", "implicit-euler"),
    "controller": ("pd", "pd-gravity", "computed-torque"),
    "friction": ("full", "viscous", "none"),
    "joint_limits": ("stop", "ignore"),
    "controller_model": ("plant", "nominal"),
}
SAMPLE_INCLUDE = ("M", "g", "C", "bias")
BACKENDS = ("serial", "ray")

#: The least work one Ray task should hold (s). Ray's cost per task on this project's 2-core
#: machine is about 1–4 ms (python/bench_sweep.py, docs/sweep.md): tasks of 0.2 s keep it
#: near 1 %, and a sweep still splits into at least `TASKS_PER_CPU` tasks per CPU when it can.
TASK_SECONDS = 0.2
#: Tasks per CPU a sweep aims at (so that uneven cases still share the CPUs out evenly).
TASKS_PER_CPU = 4


# ---------------------------------------------------------------------------------------------
# Checking the input (in the calling process, before anything runs)


def _check_backend(backend: str) -> None:
    if backend not in BACKENDS:
        raise ValueError(f"unknown backend {backend!r} (known: {', '.join(BACKENDS)})")


def _floats(where: str, value: Any, shape: tuple) -> np.ndarray:
    try:
        a = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as e:
        raise ValueError(f"{where} is not an array of numbers: {e}") from None
    if a.shape != shape:
        raise ValueError(f"{where} has shape {a.shape}, expected {shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{where} has a non-finite entry: {a.tolist()}")
    return a


def _per_joint(where: str, value: Any, nv: int) -> np.ndarray:
    a = np.asarray(value, dtype=float) if not isinstance(value, (str, bytes)) else None
    if a is None or a.shape not in ((), (1,), (nv,)):
        shape = None if a is None else a.shape
        raise ValueError(f"{where} must be one number or one per joint, shape ({nv},); got shape {shape}")
    if not np.all(np.isfinite(a)):
        raise ValueError(f"{where} has a non-finite entry: {a.tolist()}")
    return np.broadcast_to(a.reshape(-1) if a.shape == (1,) else a, (nv,))


def _check_case(k: int, case: Any, model: Model, defaults: Mapping) -> None:
    """Raises ValueError naming case k and the culprit for what can be checked before running."""
    where = f"cases[{k}]"
    if not isinstance(case, Mapping):
        raise ValueError(f"{where} is a {type(case).__name__}, not a dict of simulate keywords")
    nv = model.nv
    for key, value in case.items():
        name = key
        if name not in CASE_KEYS:
            raise ValueError(f"{where}: unknown key {key!r} (known: {', '.join(CASE_KEYS)})")
        at = f"{where}[{key!r}]"
        if name in JOINT_VECTOR_KEYS and value is not None:
            _floats(at, value, (nv,))
        elif name in PER_JOINT_KEYS and value is not None:
            a = _per_joint(at, value, nv)
            if name == "friction_scale" and np.any(a < 0):
                raise ValueError(f"{at} = {a.tolist()}: scales must be ≥ 0")
        elif name == "gravity":
            _floats(at, value, (3,))
        elif name in NAMES and value is not None:
            if not isinstance(value, str) or value.replace("_", "-") not in NAMES[name]:
                raise ValueError(f"{at} = {value!r} (known: {', '.join(NAMES[name])})")
        elif name == "payload":
            _check_payload(at, value)
        elif name in ("duration", "dt", "atol", "rtol", "max_state"):
            if not isinstance(value, (int, float)) or not math.isfinite(value) or value <= 0:
                raise ValueError(f"{at} = {value!r} must be a finite number > 0")
    # The model changes themselves (a payload on an unknown frame, asymmetric friction, ...).
    try:
        _case_model(model, case)
    except ValueError as e:
        raise ValueError(f"{where}: {e}") from None
    if case.get("controller_model") == "nominal" and case.get("controller") is None:
        raise ValueError(f"{where}: controller_model='nominal' needs a controller")
    merged = {**defaults, **case}
    if merged["duration"] / merged["dt"] > 1e7:
        raise ValueError(f"{where}: duration / dt = {merged['duration'] / merged['dt']:.3g} samples, more than 1e7")


def _check_payload(at: str, payload: Any) -> None:
    if not isinstance(payload, Mapping):
        raise ValueError(f"{at} must be a dict with keys mass, com (and optionally inertia, frame)")
    unknown = [k for k in payload if k not in PAYLOAD_KEYS]
    if unknown:
        raise ValueError(f"{at}: unknown key {unknown[0]!r} (known: {', '.join(PAYLOAD_KEYS)})")
    if "mass" not in payload:
        raise ValueError(f"{at} needs a 'mass' (kg)")
    mass = payload["mass"]
    if not isinstance(mass, (int, float)) or not math.isfinite(mass) or mass < 0:
        raise ValueError(f"{at}['mass'] = {mass!r} must be a finite number ≥ 0")
    _floats(f"{at}['com']", payload.get("com", (0.0, 0.0, 0.0)), (3,))
    if payload.get("inertia") is not None:
        _floats(f"{at}['inertia']", payload["inertia"], (3, 3))


# ---------------------------------------------------------------------------------------------
# One case (in whichever process runs it)


def _case_model(base: Model, case: Mapping) -> Model:
    """The model a case simulates: `base` with the case's gravity, payload and friction scale."""
    m = base
    if case.get("gravity") is not None:
        m = m.with_gravity(case["gravity"])
    payload = case.get("payload")
    if payload is not None:
        m = m.with_payload(
            float(payload["mass"]), payload.get("com", (0.0, 0.0, 0.0)), payload.get("inertia"), payload.get("frame")
        )
    scale = case.get("friction_scale")
    if scale is not None:
        s = np.broadcast_to(np.asarray(scale, dtype=float).reshape(-1) if np.ndim(scale) else scale, (m.nv,))
        asym = np.flatnonzero(m.coulomb_friction != m.coulomb_friction_negative)
        if asym.size:
            raise ValueError(
                f"friction_scale: joint '{m.joint_names[asym[0]]}' has direction-dependent Coulomb friction "
                f"(τc⁺ = {m.coulomb_friction[asym[0]]}, τc⁻ = {m.coulomb_friction_negative[asym[0]]}), "
                "which a scaled copy (Model.with_friction) cannot keep"
            )
        m = m.with_friction(m.damping * s, m.coulomb_friction * s)
    return m


def _simulate_kwargs(case: Mapping, defaults: Mapping) -> Dict[str, Any]:
    kw = dict(defaults)
    for key, value in case.items():
        if key in SIMULATE_KEYS:
            kw[key] = value
    return {k: v for k, v in kw.items() if v is not None or k in ("duration", "dt", "integrator")}


def _summary(index: int, tr, error: Optional[str], path: Optional[str]) -> Dict[str, Any]:
    """The summary of one case from its trajectory (the samples before a failure, if any)."""
    n = 0 if tr is None else len(tr)
    out: Dict[str, Any] = {"case": index, "error": error, "steps": 0 if tr is None else int(tr.steps)}
    if n == 0:
        out.update(t_final=None, q_final=None, qd_final=None, energy_drift=None, max_tracking_error=None)
    else:
        balance = (tr.energy - tr.energy[0]) - (tr.actuator_work - tr.friction_work - tr.impact_work)
        out.update(
            t_final=float(tr.t[-1]),
            q_final=tr.q[-1].copy(),
            qd_final=tr.qd[-1].copy(),
            energy_drift=float(np.max(np.abs(balance))),
            max_tracking_error=None if tr.q_ref is None else float(np.max(np.abs(tr.q - tr.q_ref))),
        )
    if path is not None:
        out["path"] = path
    return out


def _run_case(base: Model, index: int, case: Mapping, defaults: Mapping, out_dir: Optional[str]) -> Dict[str, Any]:
    """Runs one case; a failure (divergence, a missing file, ...) goes into the summary's error."""
    tr, error = None, None
    try:
        kw = _simulate_kwargs(case, defaults)
        model = _case_model(base, case)
        if case.get("controller_model") == "nominal":
            kw["controller_model"] = base
        tr = model.simulate(**kw)
    except SimulationError as e:
        tr, error = e.trajectory, f"SimulationError: {e}"
    except Exception as e:  # noqa: BLE001 - one failing case must not sink the sweep
        error = f"{type(e).__name__}: {e}"
    path = None
    if out_dir is not None and tr is not None:
        path = _join(out_dir, f"case-{index:06d}.parquet")
        _write_parquet(_trajectory_table(tr), path)
    return _summary(index, tr, error, path)


_MODELS: Dict[tuple, Model] = {}


def _model(spec: str) -> Model:
    """The model of a spec, loaded once per process (a file again when it has changed)."""
    key = (spec, os.stat(spec).st_mtime_ns) if os.path.isfile(spec) else (spec, None)
    m = _MODELS.get(key)
    if m is None:
        m = _MODELS[key] = load(spec)
    return m


def _absolute(path: str) -> str:
    """A local file's path made absolute, so that a worker whose working folder is not this
    process's finds it; anything else (a built-in name, a URI) as it is."""
    return os.path.abspath(path) if not _is_uri(path) and os.path.exists(path) else path


def _simulate_chunk(spec: str, chunk: List[tuple], defaults: Dict[str, Any], out_dir: Optional[str]) -> List[Dict[str, Any]]:
    """The task of `simulate_many`: the cases `chunk` = [(index, case), ...] of one task."""
    base = _model(spec)
    return [_run_case(base, index, case, defaults, out_dir) for index, case in chunk]


# ---------------------------------------------------------------------------------------------
# Parquet


def _pyarrow():
    try:
        import pyarrow
        import pyarrow.parquet
    except ImportError:
        raise ImportError('out_dir needs pyarrow: pip install "./python[parquet]" (or "./python[ray]")') from None
    return pyarrow


def _is_uri(path: str) -> bool:
    return "://" in path


def _join(out_dir: str, name: str) -> str:
    return out_dir.rstrip("/") + "/" + name if _is_uri(out_dir) else os.path.join(out_dir, name)


def _make_dir(out_dir: str) -> None:
    if _is_uri(out_dir):
        fs, path = _pyarrow().fs.FileSystem.from_uri(out_dir)
        fs.create_dir(path, recursive=True)
    else:
        os.makedirs(out_dir, exist_ok=True)


def _write_parquet(table, path: str) -> None:
    """Writes a table under a temporary name and renames it: readers never see half a file.

    Without dictionary encoding: floats of states and dynamics hardly ever repeat, and trying
    the dictionary made writing 7× slower and the file 25 % larger (50,000 × 85 floats)."""
    pa = _pyarrow()
    tmp = f"{path}.{uuid.uuid4().hex}.tmp"
    if _is_uri(path):
        fs, p = pa.fs.FileSystem.from_uri(path)
        _, t = pa.fs.FileSystem.from_uri(tmp)
        pa.parquet.write_table(table, t, filesystem=fs, use_dictionary=False)
        fs.move(t, p)
    else:
        pa.parquet.write_table(table, tmp, use_dictionary=False)
        os.replace(tmp, path)


def _trajectory_table(tr):
    """The columns of the CLI's CSV: t, q_<joint>..., qd_<joint>..., tau_<joint>..., energies."""
    pa = _pyarrow()
    columns = {"t": tr.t}
    for prefix, a in (("q", tr.q), ("qd", tr.qd), ("tau", tr.tau)):
        for j, name in enumerate(tr.joint_names):
            columns[f"{prefix}_{name}"] = a[:, j]
    columns.update(kinetic_energy=tr.kinetic_energy, potential_energy=tr.potential_energy, energy=tr.energy)
    return pa.table({k: pa.array(np.ascontiguousarray(v)) for k, v in columns.items()})


def _remove_leftovers(out_dir: str) -> None:
    """Removes the temporary files of attempts that were killed while writing (local folders)."""
    if _is_uri(out_dir):
        return
    for name in os.listdir(out_dir):
        if name.endswith(".tmp") and ".parquet." in name:
            try:
                os.remove(os.path.join(out_dir, name))
            except FileNotFoundError:
                pass


# ---------------------------------------------------------------------------------------------
# Running tasks: serial or Ray


class _Progress:
    """One line on stderr, rewritten as tasks finish: `sweep: 37/100 cases [...] 3.2 s`."""

    def __init__(self, what: str, total: int, enabled: Optional[bool]):
        self.what, self.total = what, total
        self.enabled = sys.stderr.isatty() if enabled is None else bool(enabled)
        self.started = time.perf_counter()
        self.done = 0
        self.shown = -1.0

    def add(self, k: int, retried: int = 0) -> None:
        self.done += k
        if not self.enabled:
            return
        now = time.perf_counter() - self.started
        if self.done < self.total and now - self.shown < 0.2:
            return
        self.shown = now
        rate = self.done / now if now > 0 else 0.0
        extra = f", {retried} task(s) retried" if retried else ""
        end = "\n" if self.done >= self.total else ""
        sys.stderr.write(f"\rsweep: {self.done}/{self.total} {self.what}, {now:.1f} s, {rate:.3g} {self.what}/s{extra}{end}")
        sys.stderr.flush()


_CONNECT_ATTEMPTS = 2


def _connect(address: Optional[str], num_cpus: Optional[int]):
    """Imports Ray and starts or joins a runtime unless one is up in this process."""
    try:
        import ray
    except ImportError:
        raise ImportError('backend="ray" needs Ray: pip install "./python[ray]"') from None
    if not ray.is_initialized():
        # A local start races its own processes (GCS, raylet) on a loaded machine and can fail
        # once with an internal assertion; Ray Client's server proxy can fail a first ray://
        # connection (the server it starts for the client is reaped early: ConnectionAbortedError).
        # A second attempt, after clearing the half-made one, succeeds.
        where = "a local Ray runtime" if address is None else f"the Ray cluster at {address}"
        for attempt in range(_CONNECT_ATTEMPTS):
            try:
                if address is None:
                    # "local": a new runtime on this machine, whatever other clusters it runs.
                    ray.init(address="local", num_cpus=num_cpus, include_dashboard=False, log_to_driver=True)
                else:
                    ray.init(address=address)
                break
            except Exception as e:  # AssertionError, RuntimeError, ConnectionError from Ray
                ray.shutdown()
                if attempt + 1 == _CONNECT_ATTEMPTS:
                    raise RuntimeError(f"could not start or join {where} in {_CONNECT_ATTEMPTS} attempts: {e!r}") from e
                sys.stderr.write(f"sweep: starting or joining {where} failed ({e!r}); trying again\n")
    return ray


_REMOTE: Dict[Callable, Any] = {}


def _run_tasks(
    fn: Callable,
    payloads: List[tuple],
    sizes: List[int],
    backend: str,
    address: Optional[str],
    num_cpus: Optional[int],
    max_retries: int,
    progress: _Progress,
) -> List[Any]:
    """Runs fn(*payload) for every payload, serially or as Ray tasks; returns the results in
    payload order, each exactly once."""
    if backend == "serial":
        out = []
        for p, size in zip(payloads, sizes):
            out.append(fn(*p))
            progress.add(size)
        return out
    ray = _connect(address, num_cpus)
    progress.started = time.perf_counter()  # from here on, not counting the runtime's start
    limit = num_cpus or max(1, int(ray.cluster_resources().get("CPU", 1)))
    # One CPU per task, and one thread for the batch functions inside it (the CPU it holds).
    remote = ray.remote(fn).options(
        num_cpus=1,
        max_retries=max_retries,
        retry_exceptions=False,
        runtime_env={"env_vars": {"RAYON_NUM_THREADS": "1"}},
    )
    results: Dict[int, Any] = {}
    pending: Dict[Any, int] = {}
    nxt = 0
    try:
        while nxt < len(payloads) or pending:
            while nxt < len(payloads) and len(pending) < limit:
                pending[remote.remote(*payloads[nxt])] = nxt
                nxt += 1
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                k = pending.pop(ref)
                if k in results:
                    raise RuntimeError(f"task {k} returned twice")
                results[k] = ray.get(ref)
                progress.add(sizes[k])
    except BaseException:
        # A task that failed for good (or Ctrl-C): the others are not left running.
        for ref in pending:
            ray.cancel(ref)
        raise
    missing = [k for k in range(len(payloads)) if k not in results]
    if missing:
        raise RuntimeError(f"tasks {missing} returned no result")
    return [results[k] for k in range(len(payloads))]


def _cpus(backend: str, address: Optional[str], num_cpus: Optional[int]) -> int:
    if backend == "serial":
        return 1
    if num_cpus is not None:
        return num_cpus
    ray = _connect(address, num_cpus)
    return max(1, int(ray.cluster_resources().get("CPU", 1)))


def _case_seconds(base: Model, case: Mapping, defaults: Mapping) -> float:
    """Estimates one case's run time from short runs of it (the fastest of 3 runs of at most
    200 steps, ~1 ms each)."""
    kw = _simulate_kwargs(case, defaults)
    total = kw["duration"] / kw["dt"]
    probe = min(total, 200.0)
    kw["duration"] = probe * kw["dt"]
    fastest = math.inf
    for _ in range(3):
        started = time.perf_counter()
        try:
            model = _case_model(base, case)
            if case.get("controller_model") == "nominal":
                kw["controller_model"] = base
            model.simulate(**kw)
        except Exception:  # noqa: BLE001 - an estimate only; the case reports its own error later
            pass
        fastest = min(fastest, time.perf_counter() - started)
    return fastest * total / probe


def _cases_per_task(base: Model, cases: Sequence[Mapping], defaults: Mapping, cpus: int) -> int:
    """The default task size: enough cases to fill `TASK_SECONDS` (their time estimated from
    the first case), but no more than leave `TASKS_PER_CPU` tasks for each of `cpus` CPUs."""
    fill = math.ceil(TASK_SECONDS / max(_case_seconds(base, cases[0], defaults), 1e-6))
    spread = math.ceil(len(cases) / (TASKS_PER_CPU * cpus))
    return max(1, min(fill, spread))


def _check_common(backend, num_cpus, max_retries) -> None:
    _check_backend(backend)
    if num_cpus is not None and (not isinstance(num_cpus, int) or num_cpus <= 0):
        raise ValueError(f"num_cpus = {num_cpus!r} must be a positive integer or None")
    if not isinstance(max_retries, int) or max_retries < 0:
        raise ValueError(f"max_retries = {max_retries!r} must be an integer ≥ 0")


# ---------------------------------------------------------------------------------------------
# The two functions


def simulate_many(
    model_spec: str,
    cases: Sequence[Mapping[str, Any]],
    duration: float = 5.0,
    dt: float = 1e-3,
    integrator: str = "rk4",
    backend: str = "serial",
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
    out_dir: Optional[str] = None,
    cases_per_task: Optional[int] = None,
    max_retries: int = 3,
    progress: Optional[bool] = None,
) -> List[Dict[str, Any]]:
    """Simulates every case of `cases` on the model `model_spec`; returns one summary per case,
    in case order.

    A case is a dict of `Model.simulate` keywords (`q0`, `qd0`, `tau`, `tau_file`,
    `controller`, `setpoint`, `kp`, `kd`, `amplitude`, `frequency`, `phase`, `reference_file`,
    `torque_limits`, `max_tau`, `friction`, `joint_limits`, `atol`, `rtol`, `max_state`, and
    `duration`, `dt`, `integrator` to override this call's) plus changes of the model:

        gravity          world gravity, shape (3,)                       Model.with_gravity
        payload          {"mass": kg, "com": (3,) m, "inertia": (3, 3) kg·m² about the com
                         (default 0: a point mass), "frame": a link or joint name (default:
                         the last moving joint's frame)}, added to that body  Model.with_payload
        friction_scale   one factor or one per joint on the viscous and Coulomb coefficients
        controller_model "plant" (default: the controller computes with the changed model, as
                         Model.simulate does) or "nominal": a sampled-data controller that
                         computes with the unchanged model (it does not know the payload),
                         its torque held over each dt (Model.simulate(controller_model=...))

    Each summary is a dict:

        case                the case's index
        error               None, or "SimulationError: ..." (divergence), "ValueError: ...", ...
        steps               accepted integrator steps
        t_final             time of the last sample (s); less than duration after a failure
        q_final, qd_final   the last sample's state, shape (nv,)
        energy_drift        max_t |E(t) − E(0) − (W_τ − W_f − W_s)| (J): the energy balance's
                            error (for a passive arm without friction, max |E(t) − E(0)|)
        max_tracking_error  max over samples and joints of |q_ref − q| (rad or m), for a
                            controller (q_ref: its setpoint or reference), else None
        path                with out_dir: the case's Parquet file

    A case that fails while running (diverges, a missing tau_file, ...) reports its error, with
    the values of the samples before the failure (or None), and the other cases go on. Input
    that can be checked before running (unknown keys, shapes, names) raises ValueError naming
    the case and the key.

    out_dir: each case's trajectory to `out_dir/case-NNNNNN.parquet`, one row per sample, the
    columns of `armdyn simulate`'s CSV (t, q_<joint>..., qd_<joint>..., tau_<joint>...,
    kinetic_energy, potential_energy, energy).

    backend, address, num_cpus, max_retries: see the module's documentation.
    cases_per_task: cases in one Ray task; default: as many as fill `TASK_SECONDS` (estimated
    from a 200-step run of the first case), but no more than give each CPU `TASKS_PER_CPU`
    tasks. progress: a progress line on stderr (default: when stderr is a terminal).
    """
    _check_common(backend, num_cpus, max_retries)
    if not isinstance(model_spec, (str, os.PathLike)):
        raise ValueError(f"model_spec must be a str (a built-in name or a path), not {type(model_spec).__name__}")
    model_spec = os.fsdecode(model_spec)
    cases = list(cases)
    defaults = {"duration": duration, "dt": dt, "integrator": integrator}
    for name in ("duration", "dt"):
        v = defaults[name]
        if not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
            raise ValueError(f"{name} = {v!r} must be a finite number > 0")
    if not isinstance(integrator, str) or integrator.replace("_", "-") not in NAMES["integrator"]:
        raise ValueError(f"integrator = {integrator!r} (known: {', '.join(NAMES['integrator'])})")
    if cases_per_task is not None and (not isinstance(cases_per_task, int) or cases_per_task <= 0):
        raise ValueError(f"cases_per_task = {cases_per_task!r} must be a positive integer or None")
    base = _model(model_spec)
    for k, case in enumerate(cases):
        _check_case(k, case, base, defaults)
    if not cases:
        return []
    if out_dir is not None:
        _pyarrow()
        out_dir = os.fsdecode(out_dir)
        _make_dir(out_dir)
        out_dir = _absolute(out_dir)
    model_spec = _absolute(model_spec)

    if cases_per_task is None:
        if backend == "serial":
            cases_per_task = max(1, math.ceil(len(cases) / 100))  # progress steps only
        else:
            cases_per_task = _cases_per_task(base, cases, defaults, _cpus(backend, address, num_cpus))
    indexed = []
    for k, case in enumerate(cases):
        case = dict(case)
        for key in ("tau_file", "reference_file"):
            if isinstance(case.get(key), (str, os.PathLike)):
                case[key] = _absolute(os.fsdecode(case[key]))
        indexed.append((k, case))
    chunks = [indexed[i : i + cases_per_task] for i in range(0, len(indexed), cases_per_task)]
    payloads = [(model_spec, chunk, defaults, out_dir) for chunk in chunks]
    bar = _Progress("cases", len(cases), progress)
    # Looked up at call time, so that a test can wrap the task.
    task = globals()["_simulate_chunk"]
    per_task = _run_tasks(task, payloads, [len(c) for c in chunks], backend, address, num_cpus, max_retries, bar)
    if out_dir is not None:
        _remove_leftovers(out_dir)
    results = [s for chunk in per_task for s in chunk]
    if [s["case"] for s in results] != list(range(len(cases))):
        raise RuntimeError("the tasks returned the cases out of order or more than once")
    return results


def _independent(model: Model) -> list:
    """The indices in `joint_names` of the joints that are not coupled (`Model.couplings`): on a
    model of one-axis joints, one per entry of q, q̇ and τ, in their order."""
    coupled = {c["joint"] for c in model.couplings}
    return [k for k, name in enumerate(model.joint_names) if name not in coupled]


def _bounds(model: Model, name: str, value, fallback: float) -> tuple:
    nv = model.nv
    if value is not None:
        hi = _per_joint(name, value, nv).astype(float)
        if np.any(hi < 0):
            raise ValueError(f"{name} = {hi.tolist()} must be ≥ 0")
        return -hi, hi
    velocity = model.velocity_limits[_independent(model)]
    limits = {"qd_max": velocity, "tau_max": model.effort_limits}[name]
    hi = np.where(np.isfinite(limits), limits, fallback)
    return -hi, hi


def _sample_shard(
    spec: str,
    seed: int,
    shard: int,
    start: int,
    count: int,
    include: tuple,
    friction: str,
    qd_bounds: tuple,
    tau_bounds: tuple,
    out_dir: Optional[str],
):
    """The task of `sample_dynamics`: shard `shard` (samples start..start+count)."""
    m = _model(spec)
    nv = m.nv
    rng = np.random.default_rng([seed, shard])
    qd_lo, qd_hi = (np.asarray(b, dtype=float) for b in qd_bounds)
    tau_lo, tau_hi = (np.asarray(b, dtype=float) for b in tau_bounds)
    own = _independent(m)
    lower, upper = m.lower_limits[own], m.upper_limits[own]
    lo = np.where(np.isfinite(lower), lower, -np.pi)
    hi = np.where(np.isfinite(upper), upper, np.pi)
    q = lo + (hi - lo) * rng.random((count, nv))
    qd = qd_lo + (qd_hi - qd_lo) * rng.random((count, nv))
    tau = tau_lo + (tau_hi - tau_lo) * rng.random((count, nv))
    out = {"sample": np.arange(start, start + count, dtype=np.int64), "q": q, "qd": qd, "tau": tau}
    out["qdd"] = m.forward_dynamics(q, qd, tau, friction=friction)
    if "M" in include:
        out["M"] = m.mass_matrix(q)
    if "g" in include:
        out["g"] = m.gravity(q)
    if "C" in include:
        out["C"] = m.coriolis(q, qd)
    if "bias" in include:
        out["bias"] = m.bias(q, qd)
    if out_dir is None:
        return out
    pa = _pyarrow()
    names = [m.joint_names[k] for k in own]
    columns = {"sample": out["sample"]}
    for key in ("q", "qd", "tau", "qdd") + include:
        if key in ("M", "C"):
            for i in range(nv):
                for j in range(nv):
                    columns[f"{key}_{i}_{j}"] = out[key][:, i, j]
        else:
            for j, name in enumerate(names):
                columns[f"{key}_{name}"] = out[key][:, j]
    table = pa.table({k: pa.array(np.ascontiguousarray(v)) for k, v in columns.items()})
    path = _join(out_dir, f"shard-{shard:05d}.parquet")
    _write_parquet(table, path)
    return path


def sample_dynamics(
    model_spec: str,
    n: int,
    seed: int = 0,
    backend: str = "serial",
    out_dir: Optional[str] = None,
    shard_size: int = 100_000,
    include: Sequence[str] = ("M", "g"),
    friction: str = "full",
    qd_max=None,
    tau_max=None,
    address: Optional[str] = None,
    num_cpus: Optional[int] = None,
    max_retries: int = 3,
    progress: Optional[bool] = None,
):
    """Draws `n` random states and torques of `model_spec` and computes their accelerations
    q̈ = M⁻¹ (τ − C q̇ − g − τ_f) (and, per `include`, M, g, C, C q̇ + g), shard by shard.

    Shard k holds samples k·shard_size … min((k+1)·shard_size, n) − 1, drawn from
    `numpy.random.default_rng([seed, k])`: q uniform within the joint limits (±π where a joint
    has none; the independent joints' on a model with coupled joints, whose q is theirs), q̇ uniform in ±qd_max (default: the velocity limits, 2 rad/s where none), τ
    uniform in ±tau_max (default: the effort limits, 10 N·m where none). Each shard is one task
    and is computed by the batch functions (`Model.forward_dynamics(q, qd, tau)` on all its
    states at once), so its contents depend on (seed, k, shard_size) only, not on the backend
    or the number of workers.

    Without out_dir, returns a dict of arrays over all samples: "sample" (n,), "q", "qd", "tau",
    "qdd" (n, nv), and "M", "C" (n, nv, nv), "g", "bias" (n, nv) as included. With out_dir,
    each task writes `out_dir/shard-NNNNN.parquet` (columns sample, q_<joint>..., qd_<joint>...,
    tau_<joint>..., qdd_<joint>..., M_<i>_<j>..., g_<joint>..., with i, j joint indices) and
    the call returns the shard paths in order; nothing but the paths comes back to this process.
    """
    _check_common(backend, num_cpus, max_retries)
    model_spec = os.fsdecode(model_spec)
    if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n <= 0:
        raise ValueError(f"n = {n!r} must be a positive integer")
    if isinstance(shard_size, bool) or not isinstance(shard_size, (int, np.integer)) or shard_size <= 0:
        raise ValueError(f"shard_size = {shard_size!r} must be a positive integer")
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed = {seed!r} must be an integer ≥ 0")
    include = tuple(dict.fromkeys(include))  # in the order given, once each
    bad = [x for x in include if x not in SAMPLE_INCLUDE]
    if bad:
        raise ValueError(f"include: unknown {bad[0]!r} (known: {', '.join(SAMPLE_INCLUDE)})")
    if friction not in NAMES["friction"]:
        raise ValueError(f"friction = {friction!r} (known: {', '.join(NAMES['friction'])})")
    base = _model(model_spec)
    qd_bounds = tuple(b.tolist() for b in _bounds(base, "qd_max", qd_max, 2.0))
    tau_bounds = tuple(b.tolist() for b in _bounds(base, "tau_max", tau_max, 10.0))
    if out_dir is not None:
        _pyarrow()
        out_dir = os.fsdecode(out_dir)
        _make_dir(out_dir)
        out_dir = _absolute(out_dir)
    model_spec = _absolute(model_spec)
    n, shard_size, seed = int(n), int(shard_size), int(seed)
    starts = list(range(0, n, shard_size))
    payloads = [
        (model_spec, seed, k, s, min(shard_size, n - s), include, friction, qd_bounds, tau_bounds, out_dir)
        for k, s in enumerate(starts)
    ]
    bar = _Progress("samples", n, progress)
    task = globals()["_sample_shard"]
    shards = _run_tasks(task, payloads, [p[4] for p in payloads], backend, address, num_cpus, max_retries, bar)
    if out_dir is not None:
        _remove_leftovers(out_dir)
        return shards
    return {key: np.concatenate([s[key] for s in shards]) for key in shards[0]}
