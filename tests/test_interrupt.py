"""Ctrl-C with worker processes: vcsampler.interrupt.Pool stops quietly and at once."""
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

SCRIPT = '''
import signal, sys, time
from pathlib import Path
from vcsampler.interrupt import Pool


def task(i, d):
    Path(d, f"start{i}").touch()
    time.sleep(4)
    Path(d, f"end{i}").touch()


if __name__ == "__main__":  # (spawned workers run the code above this line too)
    signal.signal(signal.SIGINT, signal.default_int_handler)  # whatever the test runner's disposition
    d = sys.argv[1]
    try:
        with Pool(2) as pool:
            futs = [pool.submit(task, i, d) for i in range(12)]
            Path(d, "submitted").touch()
            for f in futs:
                f.result()
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        sys.exit(130)
'''


def _wait_for(path: Path, timeout: float) -> None:
    t0 = time.monotonic()
    while not path.exists():
        assert time.monotonic() - t0 < timeout, f"{path.name} did not appear in {timeout} s"
        time.sleep(0.02)


def _spawn(tmp_path: Path, name: str, text: str) -> subprocess.Popen:
    """Run the script ``text`` (written to ``tmp_path / name``) with ``tmp_path`` as its argument, in a
    session of its own (its process group gets the signals), stderr captured."""
    script = tmp_path / name
    script.write_text(text)
    env = dict(os.environ, PYTHONPATH=str(Path(__file__).resolve().parents[1]))
    return subprocess.Popen([sys.executable, str(script), str(tmp_path)], stderr=subprocess.PIPE, text=True,
                            start_new_session=True, env=env)


def _interrupt(proc, ready: Path, wait: float, send, settle: float = 0.0, timeout: float = 30):
    """Once ``ready`` exists (and ``settle`` seconds later), SIGINT by ``send`` (``os.killpg``: the
    process group, as a terminal does; ``os.kill``: the process alone); returns its stderr and the
    seconds it took to exit.  The group is killed if it has not exited."""
    try:
        _wait_for(ready, wait)
        time.sleep(settle)
        send(proc.pid, signal.SIGINT)
        t0 = time.monotonic()
        err = proc.communicate(timeout=timeout)[1]
        return err, time.monotonic() - t0
    finally:
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)


@pytest.mark.parametrize("when", ["starting", "running"])
def test_ctrl_c_stops_a_pool_quietly(tmp_path, when):
    """A Ctrl-C reaches the whole process group: while the workers start up (importing) or while they
    run tasks, the pool ends within a few seconds (twelve tasks of 4 s were queued), no process prints
    a traceback, the running tasks stop where they are and no queued task starts afterwards."""
    proc = _spawn(tmp_path, "pool.py", SCRIPT)
    err, took = _interrupt(proc, tmp_path / ("submitted" if when == "starting" else "start0"), 60, os.killpg)
    assert proc.returncode == 130, err
    assert "Traceback" not in err and err.strip() == "interrupted", err
    assert took < 3.5, took  # less than one task: the running ones were stopped, the queued ones dropped
    time.sleep(0.5)
    assert not list(tmp_path.glob("end*")), sorted(p.name for p in tmp_path.iterdir())
    assert len(list(tmp_path.glob("start*"))) <= 2


ORPHAN_SCRIPT = '''
import os, signal, sys, time
from pathlib import Path
from vcsampler.interrupt import Pool, terminating


def task(i, d):
    Path(d, f"start{i}-{os.getpid()}").touch()
    try:
        time.sleep(30)
    except KeyboardInterrupt:
        Path(d, f"cleaned{i}").touch()
        raise
    Path(d, f"end{i}").touch()


if __name__ == "__main__":
    d = sys.argv[1]
    try:
        with terminating(), Pool(2) as pool:
            futs = [pool.submit(task, i, d) for i in range(6)]
            for f in futs:
                f.result()
    except KeyboardInterrupt as exc:
        print(type(exc).__name__, file=sys.stderr)
        sys.exit(143)
'''


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    return True


@pytest.mark.parametrize("how", ["SIGTERM", "SIGKILL"])
def test_workers_do_not_outlive_a_killed_parent(tmp_path, how):
    """``kill`` sent to the parent alone, not its process group: with SIGTERM the parent cleans up as
    after Ctrl-C (vcsampler.interrupt.terminating) and stops its workers; with SIGKILL it cannot, and the
    workers notice their parent has gone, stop their tasks as a Ctrl-C would (the task's clean-up runs)
    and exit within ORPHAN_GRACE_S. No task runs to its end either way."""
    from vcsampler.interrupt import ORPHAN_GRACE_S
    proc = _spawn(tmp_path, "orphan.py", ORPHAN_SCRIPT)
    pids = []
    try:
        t0 = time.monotonic()
        while len(pids) < 2:
            assert time.monotonic() - t0 < 60, "the workers did not start"
            pids = [int(p.name.split("-")[1]) for p in tmp_path.glob("start*")]
            time.sleep(0.05)
        os.kill(proc.pid, getattr(signal, how))
        err = proc.communicate(timeout=30)[1]
        t0 = time.monotonic()
        while any(_alive(p) for p in pids) and time.monotonic() - t0 < ORPHAN_GRACE_S + 10:
            time.sleep(0.1)
        assert not any(_alive(p) for p in pids), f"workers {pids} outlived their parent ({how})"
    finally:
        for p in pids:
            if _alive(p):
                os.kill(p, signal.SIGKILL)
        if proc.poll() is None:
            os.killpg(proc.pid, signal.SIGKILL)
    if how == "SIGTERM":
        assert proc.returncode == 143 and err.strip() == "Terminated", err
    assert len(list(tmp_path.glob("cleaned*"))) == 2, sorted(p.name for p in tmp_path.iterdir())
    assert not list(tmp_path.glob("end*"))


def test_a_ctrl_c_while_deferring_is_raised_afterwards_and_children_start_blocked(tmp_path):
    """The window in which a Pool spawns its workers: a SIGINT that arrives there is not lost but raised
    as KeyboardInterrupt when the block ends; a process started inside begins with SIGINT blocked (its
    SigBlk mask), so a Ctrl-C cannot interrupt its start-up."""
    import threading

    from vcsampler.interrupt import deferring
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals are the main thread's")
    before = signal.getsignal(signal.SIGINT)
    signal.signal(signal.SIGINT, signal.default_int_handler)
    try:
        reached = False
        with pytest.raises(KeyboardInterrupt):
            with deferring():
                child = subprocess.run([sys.executable, "-c", "print(open('/proc/self/status').read())"],
                                       capture_output=True, text=True, check=True).stdout
                os.kill(os.getpid(), signal.SIGINT)
                time.sleep(0.2)
                reached = True
        assert reached
        blocked = int(next(ln for ln in child.splitlines() if ln.startswith("SigBlk:")).split()[1], 16)
        assert blocked & (1 << (signal.SIGINT - 1)), child
        assert signal.getsignal(signal.SIGINT) is signal.default_int_handler
        assert signal.SIGINT not in signal.pthread_sigmask(signal.SIG_BLOCK, set())
        with deferring():  # no signal: nothing raised
            pass
    finally:
        signal.signal(signal.SIGINT, before)


KERNEL_SCRIPT = '''
import signal, sys, time
from pathlib import Path
from vcsampler.points.bestcandidate import best_candidate

if __name__ == "__main__":
    signal.signal(signal.SIGINT, signal.default_int_handler)
    best_candidate(64, seed=1)  # compiled (or loaded from numba's cache) before the clock starts
    Path(sys.argv[1], "started").touch()
    try:
        best_candidate(60000, seed=1)  # about half a minute
    except KeyboardInterrupt:
        print("interrupted", file=sys.stderr)
        sys.exit(130)
    print("finished", file=sys.stderr)
'''


def test_ctrl_c_does_not_wait_for_a_long_kernel(tmp_path):
    """The best-candidate kernel (numba, tens of seconds for large sets) runs in a helper thread
    (interrupt.run_in_thread, the kernel releasing the GIL): a Ctrl-C stops the call within a second
    instead of after the kernel."""
    proc = _spawn(tmp_path, "kernel.py", KERNEL_SCRIPT)
    err, took = _interrupt(proc, tmp_path / "started", 120, os.kill, settle=0.5, timeout=60)
    assert proc.returncode == 130 and err.strip().endswith("interrupted"), err
    assert took < 2.0, took


def test_run_in_thread_returns_and_raises_as_a_call_would():
    from vcsampler.interrupt import run_in_thread
    assert run_in_thread(divmod, 7, 2) == (3, 1)
    with pytest.raises(ZeroDivisionError):
        run_in_thread(divmod, 1, 0)


def test_a_second_ctrl_c_cannot_interrupt_the_stop_event(monkeypatch):
    """A worker whose task Ctrl-C stopped sets the pool's stop event, whose lock every worker and the
    parent share; the pool's own SIGINT can arrive right then.  It must not raise inside the event (a
    lock left held hangs the pool): the worker ignores SIGINT from the moment its task has stopped."""
    import threading

    from vcsampler import interrupt
    if threading.current_thread() is not threading.main_thread():
        pytest.skip("signals are the main thread's")

    class Event:  # a stop event that gets a second SIGINT while it sets itself
        done = False

        def is_set(self):
            return False

        def set(self):
            os.kill(os.getpid(), signal.SIGINT)
            time.sleep(0.05)  # the handler would run here
            self.done = True

    def task():
        raise KeyboardInterrupt("the first Ctrl-C")
    event = Event()
    monkeypatch.setattr(interrupt, "_STOP", event)
    before = signal.getsignal(signal.SIGINT)
    try:
        with pytest.raises(KeyboardInterrupt, match="the first Ctrl-C"):
            interrupt._call(task)
    finally:
        signal.signal(signal.SIGINT, before)
    assert event.done
