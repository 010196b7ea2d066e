"""armdyn.sweep on Ray (a local runtime with 2 CPUs, started once for this module): the same
results as the serial backend bit for bit, failures confined to their case, shards that do not
depend on the number of workers, and workers killed mid-sweep retried without losing or
duplicating a result. Skipped only where Ray is not installed (CI installs it)."""

import os
import signal

import numpy as np
import pytest

ray = pytest.importorskip("ray")
pq = pytest.importorskip("pyarrow.parquet")

from armdyn import sweep  # noqa: E402
from sweep_cases import assert_same_summaries, varied_cases  # noqa: E402


@pytest.fixture(scope="module")
def runtime():
    if ray.is_initialized():
        ray.shutdown()
    sweep._connect(None, 2)  # what the first backend="ray" call does: a local runtime
    assert ray.is_initialized() and ray.cluster_resources()["CPU"] == 2
    yield
    ray.shutdown()


def test_ray_equals_serial_bit_for_bit_on_100_cases(runtime, tmp_path):
    cases = varied_cases(100)
    serial = sweep.simulate_many("ur5", cases, duration=0.2, dt=1e-3, out_dir=tmp_path / "serial")
    on_ray = sweep.simulate_many("ur5", cases, duration=0.2, dt=1e-3, backend="ray", out_dir=tmp_path / "ray")
    assert all(s["error"] is None for s in serial)
    for s in serial + on_ray:
        s.pop("path")
    assert_same_summaries(on_ray, serial)
    # ... and the trajectories on disk, column by column.
    for k in range(100):
        a = pq.read_table(tmp_path / "serial" / f"case-{k:06d}.parquet")
        b = pq.read_table(tmp_path / "ray" / f"case-{k:06d}.parquet")
        assert a.equals(b), k


def test_task_sizes_do_not_change_the_results(runtime):
    cases = varied_cases(12, seed=5)
    serial = sweep.simulate_many("ur5", cases, duration=0.1)
    for per_task in (1, 5, 12):
        assert_same_summaries(sweep.simulate_many("ur5", cases, duration=0.1, backend="ray", cases_per_task=per_task), serial)


def test_a_diverging_case_reports_its_error_and_the_others_complete(runtime):
    cases = varied_cases(10, seed=1)
    cases[4] = dict(tau=np.full(6, 1e9))
    results = sweep.simulate_many("ur5", cases, duration=0.2, backend="ray", cases_per_task=3)
    assert results[4]["error"].startswith("SimulationError: simulation diverged at step 1")
    assert [r["case"] for r in results] == list(range(10))
    assert all(r["error"] is None and r["steps"] > 0 for k, r in enumerate(results) if k != 4)
    assert_same_summaries(results, sweep.simulate_many("ur5", cases, duration=0.2))


def test_sample_shards_are_identical_for_one_and_two_workers(runtime, tmp_path):
    runs = {}
    for name, kw in [("serial", {}), ("one", dict(backend="ray", num_cpus=1)), ("two", dict(backend="ray", num_cpus=2))]:
        runs[name] = sweep.sample_dynamics("panda", n=5000, seed=7, shard_size=1000, out_dir=tmp_path / name, **kw)
    for k in range(5):
        files = [runs[name][k] for name in ("serial", "one", "two")]
        tables = [pq.read_table(f) for f in files]
        assert tables[0].num_rows == 1000
        assert tables[0].equals(tables[1]) and tables[0].equals(tables[2]), k
        data = [open(f, "rb").read() for f in files]
        assert data[0] == data[1] == data[2], k
    # In memory too.
    a = sweep.sample_dynamics("panda", n=3000, seed=7, shard_size=1000, backend="ray", num_cpus=2)
    b = sweep.sample_dynamics("panda", n=3000, seed=7, shard_size=1000)
    assert a.keys() == b.keys() and all(np.array_equal(a[k], b[k]) for k in a)


def test_workers_killed_mid_sweep_are_retried_and_every_result_arrives_once(runtime, tmp_path, monkeypatch):
    marks = str(tmp_path / "marks")
    os.mkdir(marks)
    real_task = sweep._simulate_chunk

    def dies_on_its_first_attempt(spec, chunk, defaults, out_dir):
        """Every other task writes its first case's file, then kills its own worker process;
        the retry (a new worker) does the whole task."""
        first = chunk[0][0]
        mark = os.path.join(marks, str(first))
        if (first // len(chunk)) % 2 == 0 and not os.path.exists(mark):
            open(mark, "w").close()
            real_task(spec, chunk[:1], defaults, out_dir)
            os.kill(os.getpid(), signal.SIGKILL)
        return real_task(spec, chunk, defaults, out_dir)

    monkeypatch.setattr(sweep, "_simulate_chunk", dies_on_its_first_attempt)
    cases = varied_cases(40, seed=2)
    out = tmp_path / "runs"
    results = sweep.simulate_many("ur5", cases, duration=0.1, backend="ray", cases_per_task=5, out_dir=out)
    monkeypatch.undo()
    killed = sorted(int(x) for x in os.listdir(marks))
    assert killed == [0, 10, 20, 30]  # tasks 0, 2, 4, 6 died once each
    assert [r["case"] for r in results] == list(range(40))
    assert sorted(os.listdir(out)) == [f"case-{k:06d}.parquet" for k in range(40)]  # no leftovers
    serial = sweep.simulate_many("ur5", cases, duration=0.1, out_dir=tmp_path / "serial")
    for a, b in zip(results, serial):
        assert os.path.basename(a.pop("path")) == os.path.basename(b.pop("path"))
    assert_same_summaries(results, serial)
    for k in killed:
        assert pq.read_table(out / f"case-{k:06d}.parquet").equals(pq.read_table(tmp_path / "serial" / f"case-{k:06d}.parquet"))


def test_without_retries_a_killed_task_fails_the_sweep(runtime, tmp_path, monkeypatch):
    real_task = sweep._sample_shard

    def always_dies(*args):
        os.kill(os.getpid(), signal.SIGKILL)
        return real_task(*args)

    monkeypatch.setattr(sweep, "_sample_shard", always_dies)
    with pytest.raises(ray.exceptions.RayError):
        sweep.sample_dynamics("ur5", n=10, backend="ray", max_retries=0)


def test_progress_line(runtime, capsys):
    sweep.simulate_many("planar2", [{}] * 6, duration=0.01, backend="ray", cases_per_task=2, progress=True)
    err = capsys.readouterr().err
    assert "sweep: 6/6 cases" in err


def test_relative_paths_mean_the_callers_folder(runtime, tmp_path, monkeypatch):
    """Workers need not share the caller's working folder: out_dir, model and torque files
    given relative to it are found and written there."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "tau.csv").write_text("t,tau_joint1,tau_joint2\n0,1,0\n1,1,0\n")
    results = sweep.simulate_many("planar2", [dict(tau_file="tau.csv")] * 3, duration=0.1, backend="ray",
                                  cases_per_task=1, out_dir="runs")
    assert all(r["error"] is None for r in results), results[0]["error"]
    assert sorted(os.listdir(tmp_path / "runs")) == [f"case-{k:06d}.parquet" for k in range(3)]
    assert results[0]["path"] == str(tmp_path / "runs" / "case-000000.parquet")
    assert sweep.sample_dynamics("planar2", n=10, backend="ray", out_dir="data") == [str(tmp_path / "data" / "shard-00000.parquet")]
