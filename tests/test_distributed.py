"""Sweeps across processes (``jax.distributed``): 2 local processes × 2 CPU devices give
the single-process result, every process gets all of it, and only process 0 writes."""

import csv
import json
import os
import socket
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import aerojax as aj
from aerojax.cli import main
from aerojax.studies.sweep import _merge, _share, distributed_settings, initialize_distributed

GRID = ["--param", "mu=20:60:3", "--param", "a_h=-0.4:0.4:3"]
SWEEP = ["sweep", "--case", "1", "--modes", "2", "1", "1", *GRID, "--sensitivities", "mu"]

# Each process runs the CLI, whose sweep is wrapped to print what this process got and,
# on process 0, the single-process sweep of the same points on the same 2 devices
# (``distributed=False``: all 9 points, 6 per call as in each process's share of 5, so the
# programs compiled already serve).
_WORKER = textwrap.dedent("""
    import json, sys
    import jax
    import numpy as np
    import aerojax
    from aerojax.cli import main

    def arrays(r):
        return {"speed": r.speed, "freq": r.frequency, "status": r.status,
                "div": r.divergence_speed, "div_status": r.divergence_status,
                "dmu": r.sensitivities["mu"]}

    got = {}
    real = aerojax.sweep

    def spy(*args, **kw):
        result = real(*args, **kw)
        got["merged"] = arrays(result)
        if jax.process_index() == 0:
            single = real(*args, **{**kw, "distributed": False, "chunk_size": 5})
            got["single"] = arrays(single)
        return result

    aerojax.sweep = spy
    got["code"] = main(sys.argv[1:])
    print(json.dumps(jax.tree.map(lambda x: np.asarray(x).tolist(), got)))
""")


def _env() -> dict:
    """This environment without any cluster settings, with 2 CPU devices per process."""
    env = {k: v for k, v in os.environ.items()
           if not k.startswith(("AEROJAX_", "JAX_COORDINATOR", "SLURM_", "OMPI_", "PMI_"))
           and "proxy" not in k.lower()}
    flags = env.get("XLA_FLAGS", "")
    env.update(XLA_FLAGS=f"{flags} --xla_force_host_platform_device_count=2".strip(),
               JAX_PLATFORMS="cpu", AEROJAX_CACHE_DIR=env.get("JAX_COMPILATION_CACHE_DIR", "off"))
    return env


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def _launch(argvs, timeout=240):
    """Run ``python -c _WORKER ARGV`` for each ARGV at once; (returncode, stdout) each."""
    procs = [subprocess.Popen([sys.executable, "-c", _WORKER, *argv], env=_env(),
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
             for argv in argvs]
    try:
        outs = [p.communicate(timeout=timeout) for p in procs]
    except subprocess.TimeoutExpired:
        for p in procs:
            p.kill()
        pytest.fail(f"a distributed sweep hung for more than {timeout} s")
    for p, (_, err) in zip(procs, outs):
        assert p.returncode == 0, err[-3000:]
    return [out for out, _ in outs]


@pytest.mark.slow  # moved out of the 5-minute default tier (~56 s there)
def test_two_processes_match_one_and_only_process_0_writes(tmp_path):
    """Two processes × 2 CPU devices, each through ``aerojax sweep --distributed``."""
    port = _free_port()
    outs = _launch([[*SWEEP, "--out", str(tmp_path / f"out{i}"), "--distributed",
                     "--coordinator", f"127.0.0.1:{port}", "--num-processes", "2",
                     "--process-id", str(i)] for i in (0, 1)])
    # gloo's own lines ("[Gloo] Rank 0 is connected ...") aside
    lines = [[x for x in out.splitlines() if not x.startswith("[Gloo]")] for out in outs]
    runs = [json.loads(x[-1]) for x in lines]
    ref = runs[0]["single"]
    assert "single" not in runs[1]
    for run in runs:  # every process holds the whole merged result
        assert run["code"] == 0
        got = run["merged"]
        assert got["status"] == ref["status"] and got["div_status"] == ref["div_status"]
        for key in ("speed", "freq", "div", "dmu"):
            np.testing.assert_allclose(got[key], ref[key], rtol=1e-10, err_msg=key)
    # process 0 alone prints and writes; its CSV holds the merged result
    assert len(lines[0]) == 2 and lines[0][0].startswith("aerojax sweep: 9 points, 9 with")
    assert len(lines[1]) == 1 and not (tmp_path / "out1").exists()
    with open(tmp_path / "out0" / "sweep.csv") as f:
        rows = list(csv.DictReader(f))
    assert [float(r["flutter_speed"]) for r in rows] == pytest.approx(
        np.ravel(ref["speed"]), rel=1e-10)
    assert [r["status"] for r in rows] == ["found"] * 9
    assert (tmp_path / "out0" / "sweep.png").stat().st_size > 0


@pytest.mark.parametrize("n, count", [(9, 2), (1, 3), (7, 4), (8, 4), (5, 1)])
def test_shares_cover_every_point_once_and_merge_in_order(monkeypatch, n, count):
    """The interleaved shares, gathered as process_allgather stacks them, give back every
    point in order (the all-gather simulated here, in one process)."""
    import jax
    from jax.experimental import multihost_utils

    points = np.arange(2.0 * n).reshape(n, 2)
    shares = [_share(points, p, count) for p in range(count)]
    assert len({len(s) for s in shares}) == 1
    results = [(s[:, 0], s[:, 1], s[:, 0].astype(np.int32), -s[:, 0],
                -s[:, 0].astype(np.int32), {"mu": 2 * s[:, 1]}) for s in shares]
    sent = []

    def record(tree):
        sent.append(tree)
        raise StopIteration

    monkeypatch.setattr(multihost_utils, "process_allgather", record)
    for r in results:  # what each process sends
        with pytest.raises(StopIteration):
            _merge(r, n)
    monkeypatch.setattr(multihost_utils, "process_allgather",
                        lambda tree: jax.tree.map(lambda *x: np.stack(x), *sent))
    speed, freq, status, div, div_status, grads = _merge(results[0], n)
    np.testing.assert_array_equal(speed, points[:, 0])
    np.testing.assert_array_equal(freq, points[:, 1])
    np.testing.assert_array_equal(div, -points[:, 0])
    np.testing.assert_array_equal(grads["mu"], 2 * points[:, 1])
    np.testing.assert_array_equal(status, points[:, 0].astype(np.int32))
    np.testing.assert_array_equal(div_status, -points[:, 0].astype(np.int32))
    assert status.dtype == div_status.dtype == np.int32


def test_settings_come_from_arguments_then_environment(monkeypatch):
    for var in ("AEROJAX_COORDINATOR", "AEROJAX_NUM_PROCESSES", "AEROJAX_PROCESS_ID"):
        monkeypatch.delenv(var, raising=False)
    assert distributed_settings() == (None, None, None)
    monkeypatch.setenv("AEROJAX_COORDINATOR", "node0:1234")
    monkeypatch.setenv("AEROJAX_NUM_PROCESSES", "4")
    monkeypatch.setenv("AEROJAX_PROCESS_ID", "3")
    assert distributed_settings() == ("node0:1234", 4, 3)
    assert distributed_settings("h:1", 2, 0) == ("h:1", 2, 0)
    with pytest.raises(aj.AerojaxInputError, match="process_id = 5 is not allowed: it must be "
                       "< AEROJAX_NUM_PROCESSES = 4"):
        distributed_settings(process_id=5)
    monkeypatch.setenv("AEROJAX_NUM_PROCESSES", "two")
    with pytest.raises(aj.AerojaxInputError, match="AEROJAX_NUM_PROCESSES = 'two' is not "
                       "allowed: it must be an integer >= 1"):
        distributed_settings()
    with pytest.raises(aj.AerojaxInputError, match="coordinator_address = 'node0' is not "
                       "allowed: it must be HOST:PORT"):
        distributed_settings("node0", 2, 0)
    with pytest.raises(aj.AerojaxInputError, match="num_processes = 0 is not allowed"):
        initialize_distributed("h:1", 0, 0)


def test_distributed_needs_jax_distributed_and_local_devices():
    import jax

    base = aj.paper_wing_parameters(1)
    with pytest.raises(aj.AerojaxInputError, match="distributed = True is not allowed before "
                       "jax.distributed is initialized"):
        aj.sweep(base, {"mu": [30.0]}, (2, 1, 1), distributed=True)
    with pytest.raises(aj.AerojaxInputError, match="distributed = 'yes' is not allowed"):
        aj.sweep(base, {"mu": [30.0]}, (2, 1, 1), distributed="yes")
    with pytest.raises(aj.AerojaxInputError, match="devices = \\[\\] is not allowed"):
        aj.sweep(base, {"mu": [30.0]}, (2, 1, 1), devices=[])
    assert jax.process_count() == 1


def test_nothing_given_and_no_cluster_is_refused():
    """In a fresh process (JAX not started), with no settings anywhere."""
    code = ("from aerojax.studies.sweep import initialize_distributed\n"
            "try:\n    initialize_distributed()\n"
            "except Exception as e:\n    print(type(e).__name__, e)\n")
    out = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True,
                         text=True, timeout=60, check=True).stdout
    assert out.startswith("AerojaxInputError a distributed sweep needs coordinator_address "
                          "(or AEROJAX_COORDINATOR), num_processes (or AEROJAX_NUM_PROCESSES)")


@pytest.mark.parametrize("extra, words", [
    (["--coordinator", "h:1"], "--coordinator = h:1 is not allowed: it applies only with "
                               "--distributed"),
    (["--process-id", "1"], "--process-id = 1 is not allowed: it applies only with "
                            "--distributed"),
    (["--distributed", "--coordinator", "nohost"], "--coordinator = nohost is not allowed: it "
                                                   "must be HOST:PORT"),
    (["--distributed", "--num-processes", "0"], "--num-processes = 0 is not allowed: it must "
                                                "be an integer >= 1"),
    (["--distributed", "--process-id", "-1"], "--process-id = -1 is not allowed"),
    (["--distributed", "--num-processes", "2", "--process-id", "2"],
     "--process-id = 2 is not allowed: it must be < --num-processes = 2"),
])
def test_bad_distributed_options_exit_2_with_one_line(capsys, monkeypatch, tmp_path, extra,
                                                      words):
    monkeypatch.setenv("AEROJAX_CACHE_DIR", "off")
    for var in ("AEROJAX_COORDINATOR", "AEROJAX_NUM_PROCESSES", "AEROJAX_PROCESS_ID"):
        monkeypatch.delenv(var, raising=False)
    code = main([*SWEEP, "--out", str(tmp_path / "out"), *extra])
    out, err = capsys.readouterr()
    assert code == 2 and out == "" and err.count("\n") == 1
    assert err.startswith("aerojax: error: ") and words in err, err
    assert not (tmp_path / "out").exists()
