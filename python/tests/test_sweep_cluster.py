"""armdyn.sweep on a real two-node Ray cluster on this machine: `ray start --head` and a second
`ray start --address` on localhost, each with its own ports and temporary folder. The head has
no CPU for tasks, so every task runs on the second node, in its own raylet and object store,
and its results cross to the driver as they would across machines. Both nodes are stopped
afterwards, whatever happens (each `ray start --block` is a child of this test, ended by its
process id, then its process group)."""

import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")
pq = pytest.importorskip("pyarrow.parquet")

from armdyn import sweep  # noqa: E402
from sweep_cases import assert_same_summaries, varied_cases  # noqa: E402

RAY = str(Path(sys.executable).with_name("ray"))


def free_ports(n):
    """n distinct ports free now (bound, read, released together)."""
    socks = [socket.socket() for _ in range(n)]
    try:
        for s in socks:
            s.bind(("127.0.0.1", 0))
        return [s.getsockname()[1] for s in socks]
    finally:
        for s in socks:
            s.close()


def free_range(width):
    """The first port of `width` consecutive ports free now, for a node's workers."""
    for base in range(31000, 60000, width + 7):
        try:
            socks = []
            for p in range(base, base + width):
                s = socket.socket()
                socks.append(s)
                s.bind(("127.0.0.1", p))
            return base
        except OSError:
            continue
        finally:
            for s in socks:
                s.close()
    raise RuntimeError("no free port range")


class Node:
    """`ray start ... --block` as a child process in its own process group."""

    def __init__(self, name, args, temp_dir, log_dir):
        self.name = name
        ports = free_ports(7)
        workers = free_range(40)
        self.log = open(log_dir / f"{name}.log", "w")
        command = [
            RAY, "start", "--block", "--disable-usage-stats",
            "--node-ip-address=127.0.0.1", f"--temp-dir={temp_dir}",
            f"--node-manager-port={ports[0]}", f"--object-manager-port={ports[1]}",
            f"--dashboard-agent-listen-port={ports[2]}", f"--dashboard-agent-grpc-port={ports[3]}",
            f"--metrics-export-port={ports[4]}", f"--runtime-env-agent-port={ports[5]}",
            f"--min-worker-port={workers}", f"--max-worker-port={workers + 39}",
            "--object-store-memory=100000000",
        ] + args
        env = dict(os.environ, RAY_USAGE_STATS_ENABLED="0")
        self.process = subprocess.Popen(command, stdout=self.log, stderr=subprocess.STDOUT, env=env, start_new_session=True)

    def stop(self):
        """SIGTERM to `ray start --block` (it stops the node's processes), then, after 60 s,
        SIGKILL to its process group."""
        if self.process.poll() is None:
            self.process.send_signal(signal.SIGTERM)
            try:
                self.process.wait(60)
            except subprocess.TimeoutExpired:
                pass
        try:
            os.killpg(self.process.pid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
        self.process.wait()
        self.log.close()


def wait_for(what, predicate, seconds=120):
    deadline = time.monotonic() + seconds
    while time.monotonic() < deadline:
        if predicate():
            return
        time.sleep(0.5)
    raise TimeoutError(what)


def leftovers(temp_dirs):
    """Processes still running that belong to these nodes (their command lines name the
    nodes' temporary folders)."""
    found = []
    for pid in os.listdir("/proc"):
        if not pid.isdigit():
            continue
        try:
            cmd = Path(f"/proc/{pid}/cmdline").read_bytes().decode(errors="replace")
        except OSError:
            continue
        if any(d in cmd for d in temp_dirs):
            found.append((int(pid), cmd.replace("\0", " ")[:200]))
    return found


@pytest.fixture()
def cluster(tmp_path):
    if ray.is_initialized():
        ray.shutdown()
    # Ray 2.61 and newer start a node only with an authentication token (older ones ignore it):
    # the session's RAY_AUTH_TOKEN (conftest.py) reaches both nodes through their environment
    # and this process, the driver, as one token on a real cluster.
    assert os.environ.get("RAY_AUTH_TOKEN")
    # Short folders: Ray's Unix sockets live under them (a path holds at most 107 bytes).
    temp_dirs = [tempfile.mkdtemp(prefix="ard-head-"), tempfile.mkdtemp(prefix="ard-node-")]
    nodes = []
    try:
        gcs_port, client_port = free_ports(2)
        address = f"127.0.0.1:{gcs_port}"
        head = Node("head", ["--head", f"--port={gcs_port}", f"--ray-client-server-port={client_port}",
                             "--num-cpus=0", "--include-dashboard=false"], temp_dirs[0], tmp_path)
        nodes.append(head)
        wait_for("the head", lambda: "Ray runtime started" in (tmp_path / "head.log").read_text() or head.process.poll() is not None)
        assert head.process.poll() is None, (tmp_path / "head.log").read_text()
        node = Node("node", [f"--address={address}", "--num-cpus=2"], temp_dirs[1], tmp_path)
        nodes.append(node)
        wait_for("the second node", lambda: "Ray runtime started" in (tmp_path / "node.log").read_text() or node.process.poll() is not None)
        assert node.process.poll() is None, (tmp_path / "node.log").read_text()
        yield address, f"ray://127.0.0.1:{client_port}"
    finally:
        if ray.is_initialized():
            ray.shutdown()
        for n in reversed(nodes):
            n.stop()
        # Anything of these nodes that outlived its node (never seen; ended by its id).
        for pid, _ in leftovers(temp_dirs):
            try:
                os.kill(pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
        for d in temp_dirs:
            shutil.rmtree(d, ignore_errors=True)


def test_a_two_node_cluster_gives_the_serial_results(cluster, tmp_path):
    address, client_address = cluster
    cases = varied_cases(30, seed=3)
    serial = sweep.simulate_many("ur5", cases, duration=0.2)
    # The sweep joins the running cluster itself (no runtime is up in this process).
    assert not ray.is_initialized()
    results = sweep.simulate_many("ur5", cases, duration=0.2, backend="ray", address=address, cases_per_task=4)
    nodes = [n for n in ray.nodes() if n["Alive"]]
    assert len(nodes) == 2 and ray.cluster_resources()["CPU"] == 2
    assert ray.get_runtime_context().gcs_address.endswith(":" + address.split(":")[1])
    assert_same_summaries(results, serial)
    # Shards written by the second node's workers.
    paths = sweep.sample_dynamics("ur5", n=3000, seed=2, shard_size=1000, backend="ray", address=address,
                                  out_dir=tmp_path / "ray")
    local = sweep.sample_dynamics("ur5", n=3000, seed=2, shard_size=1000, out_dir=tmp_path / "serial")
    for a, b in zip(paths, local):
        assert Path(a).read_bytes() == Path(b).read_bytes()
    # Through Ray Client (ray://), as from a laptop outside the cluster.
    ray.shutdown()
    results = sweep.simulate_many("ur5", cases[:8], duration=0.2, backend="ray", address=client_address)
    assert ray.util.client.ray.is_connected()
    assert_same_summaries(results, serial[:8])


def test_the_cluster_was_stopped(tmp_path):
    """Runs after the cluster test: nothing of its nodes is left (the fixture's teardown)."""
    assert not ray.is_initialized()
    mine = [cmd for _, cmd in leftovers(["/ard-head-", "/ard-node-"])]
    assert mine == []
