"""Scale-out: the per-task lock files, two runs over one cache, and a Dask LocalCluster with a killed worker."""
import json
import os
import signal
import subprocess
import sys
import threading
import time
from pathlib import Path

import numpy as np
import pytest

from vcsampler.io import file_lock, lock_holder

_HOLD = """
import sys, time
from vcsampler.io import file_lock
with file_lock(sys.argv[1]):
    print("held", flush=True)
    time.sleep(60)
"""


def test_file_lock_is_exclusive_and_dies_with_its_holder(tmp_path):
    path = tmp_path / "sub" / "task.lock"
    child = subprocess.Popen([sys.executable, "-c", _HOLD, str(path)], stdout=subprocess.PIPE, text=True)
    try:
        assert child.stdout.readline().strip() == "held"
        assert lock_holder(path)["pid"] == child.pid
        got = threading.Event()

        def take():
            with file_lock(path, poll_s=0.01):
                got.set()
        t = threading.Thread(target=take, daemon=True)
        t.start()
        time.sleep(0.5)
        assert not got.is_set()              # the child holds it
        os.kill(child.pid, signal.SIGKILL)   # a killed holder leaves no stale lock
        t.join(10)
        assert got.is_set()
    finally:
        child.kill()
        child.wait()
    assert not path.exists() and lock_holder(path) is None  # removed on release


def test_file_lock_mode_follows_the_umask(tmp_path):
    old = os.umask(0o022)
    try:
        with file_lock(tmp_path / "a.lock") as p:
            assert (os.stat(p).st_mode & 0o777) == 0o644
            assert json.loads(Path(p).read_text())["pid"] == os.getpid()
    finally:
        os.umask(old)


def _cfg(tmp_path, cache, **kw):
    from vcsampler.harness import runner
    base = dict(scenes=("soft_shadow",), samplers=("independent", "vcsampler"), spp=(4, 16), seeds=3, size=32,
                ref_spp=64, out=str(tmp_path / "out"), cache=str(cache), jobs=1, progress=False,
                denoise=runner.denoise.available())
    base.update(kw)
    return runner.EvalConfig(**base)


def _measures(data):
    return {(r["scene"], r["sampler"], r["spp"], r["seed"]): {k: v for k, v in r.items() if k != "time_s"}
            for r in data["records"]}


def _cache_files(cache):
    return sorted(str(p.relative_to(cache)) for p in Path(cache).rglob("*")
                  if p.is_file() and not p.name.endswith(".lock"))


_RUN = """
import json, sys
from vcsampler.harness import runner
cfg = runner.EvalConfig(**json.loads(sys.argv[1]))
print("rendered", runner.run(cfg)["rendered"])
"""


@pytest.mark.slow
def test_two_runs_over_one_cache_render_each_task_once(mi_variant, tmp_path):
    cache = tmp_path / "cache"
    cfg = dict(scenes=["soft_shadow"], samplers=["independent", "stratified"], spp=[1, 4, 16], seeds=3, size=16,
               ref_spp=64, out=str(tmp_path / "out"), cache=str(cache), jobs=1, progress=False)
    procs = [subprocess.Popen([sys.executable, "-c", _RUN, json.dumps(cfg)], stdout=subprocess.PIPE, text=True,
                              stderr=subprocess.PIPE) for _ in range(2)]
    outs = [p.communicate(timeout=600) for p in procs]
    assert all(p.returncode == 0 for p in procs), [o[1][-1500:] for o in outs]
    done = [int(o[0].split()[-1]) for o in outs]
    # independent 1/4/16 and stratified 1/4/16: 6 tasks x 3 seeds, each rendered by exactly one run
    assert sum(done) == 18
    assert len(list(cache.rglob("*.npz"))) == 18 and not list(cache.rglob("*.lock"))


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    cl = distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=None,
                                  silence_logs=40)
    client = distributed.Client(cl)
    yield cl, client
    client.close()
    cl.close()


@pytest.mark.slow
def test_local_cluster_gives_the_local_numbers_and_reuses_the_cache(mi_variant, tmp_path, cluster):
    from vcsampler.harness import runner
    _, client = cluster
    local = runner.run(_cfg(tmp_path, tmp_path / "local", jobs=2))
    remote = runner.run(_cfg(tmp_path, tmp_path / "remote", dask=client.scheduler.address))
    assert remote["rendered"] == local["rendered"] == 2 * 2 * 3
    assert _measures(remote) == _measures(local)                # the same bits, records and all
    assert _cache_files(tmp_path / "remote") == _cache_files(tmp_path / "local")   # the same cache keys
    again = runner.run(_cfg(tmp_path, tmp_path / "local", dask=client.scheduler.address))
    assert again["rendered"] == 0 and _measures(again) == _measures(local)


@pytest.mark.slow
def test_a_worker_killed_mid_task_is_retried(mi_variant, tmp_path, cluster):
    from vcsampler.harness import runner
    _, client = cluster
    cache = tmp_path / "cache"
    cfg = _cfg(tmp_path, cache, dask=client.scheduler.address, spp=(16, 64), seeds=4)
    result, killed = {}, []

    def go():
        result["data"] = runner.run(cfg)
    t = threading.Thread(target=go)
    t.start()
    deadline = time.time() + 240
    while not killed and t.is_alive() and time.time() < deadline:
        for lock in (cache / "renders").rglob("spp*.lock") if (cache / "renders").exists() else []:
            holder = lock_holder(lock)
            if holder and holder.get("pid") not in (None, os.getpid()):
                os.kill(holder["pid"], signal.SIGKILL)
                killed.append((lock.name, holder["pid"]))
                break
        time.sleep(0.005)
    t.join(600)
    assert killed, "no render task was caught in progress"
    print("killed", killed)
    data = result["data"]
    assert len(data["records"]) == 2 * 2 * 4
    for p in cache.rglob("*.npz"):           # no entry is corrupt
        runner.load_render(p)
    local = runner.run(_cfg(tmp_path, tmp_path / "local", spp=(16, 64), seeds=4))
    assert _measures(data) == _measures(local)
    assert all(np.isfinite(r["mse"]) for r in data["records"])
