"""Renders that Ctrl-C interrupted.

On SIGINT Mitsuba's integrators wind the render down ("Received interrupt signal, winding down..") and
``mi.render`` returns normally -- in scalar variants with the blocks not yet rendered left black, in the
JIT variants after the kernel completes -- and Python's own handler may not see the signal (where it
does, its KeyboardInterrupt comes out of ``mi.render`` wrapped in Dr.Jit's RuntimeError).  An image
like that must not be measured, cached or written as a result: :func:`render` raises
``KeyboardInterrupt`` instead, which the command line turns into a non-zero exit.

A terminal's Ctrl-C reaches every process of its group, a pool's workers too.  Workers are started with
SIGINT blocked, then ignored (:func:`deferring`), so one that is starting up or waiting for work does not print a
traceback; :class:`Pool` runs each task with Python's handler back in place, so a task stops as any
interrupted code does (its files removed by their writers), and a task picked up after the pool was
told to stop raises at once instead of running to its end.

SIGTERM (``kill``, a job scheduler's time limit) is handled like Ctrl-C where :func:`terminating` is in
force -- the command line's ``main`` -- by raising :class:`Terminated`, a ``KeyboardInterrupt``, so the
same clean-up runs.  A pool's workers also watch their parent: when it is gone (killed with SIGKILL,
say) a worker stops its running task as a Ctrl-C would and exits within :data:`ORPHAN_GRACE_S`
seconds, instead of rendering on for nobody.
"""
from __future__ import annotations

import contextlib
import multiprocessing
import os
import signal
import threading
from concurrent.futures import ProcessPoolExecutor
from multiprocessing import get_context
from multiprocessing.connection import wait

ORPHAN_GRACE_S = 5.0
"""Seconds an orphaned worker gives its interrupted task to clean up before it exits."""


class Terminated(KeyboardInterrupt):
    """Raised by :func:`terminating`'s SIGTERM handler: a ``KeyboardInterrupt``, so everything that
    cleans up after a Ctrl-C cleans up after ``kill`` too."""


@contextlib.contextmanager
def _handler(signum, handler):
    """``handler`` for signal ``signum`` inside the block, the previous one restored after (from the
    main thread, where Python runs signal handlers; elsewhere a no-op)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signum, handler)
    try:
        yield
    finally:
        signal.signal(signum, old)


def _raise_terminated(signum, frame):
    raise Terminated("terminated (SIGTERM)")


def terminating():
    """SIGTERM raises :class:`Terminated` inside the block (from the main thread; elsewhere a no-op)."""
    return _handler(signal.SIGTERM, _raise_terminated)


def render(scene, integrator=None, **kwargs):
    """``mi.render(scene, integrator=integrator, **kwargs)``; raises ``KeyboardInterrupt`` when a SIGINT
    stopped the integrator during the render (``Integrator.should_stop()``, which the next render resets)."""
    import mitsuba as mi
    try:
        img = (mi.render(scene, integrator=integrator, **kwargs) if integrator is not None
               else mi.render(scene, **kwargs))
    except RuntimeError as exc:  # Python's own KeyboardInterrupt, raised inside Dr.Jit's custom op, comes wrapped
        if interrupted(exc):
            raise KeyboardInterrupt("the render was interrupted (SIGINT)") from None
        raise
    used = integrator if integrator is not None else scene.integrator()
    if used is not None and used.should_stop():
        raise KeyboardInterrupt("the render was interrupted (SIGINT)")
    return img


def interrupted(exc) -> bool:
    """Whether ``exc`` is a KeyboardInterrupt or has one among its causes (an import that Ctrl-C stopped
    fails with an ImportError, a render with Dr.Jit's RuntimeError)."""
    return cause(exc) is not None


def cause(exc) -> KeyboardInterrupt | None:
    """The KeyboardInterrupt (or :class:`Terminated`) that ``exc`` is or has among its causes, or None."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return exc
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return None



def run_in_thread(fn, *args):
    """``fn(*args)`` in a helper thread, waited for in steps, so that a Ctrl-C (or SIGTERM under
    :func:`terminating`) raises in the calling thread at once instead of after ``fn`` returns.

    For long compiled kernels that release the GIL (numba ``nogil=True``): a kernel that holds it would
    keep the handler from running anyway.  On an interrupt the helper thread (a daemon) runs on to its
    end and its result is dropped; the caller must not use what it writes into.  Off the main thread,
    where no signal arrives, ``fn`` is simply called."""
    if threading.current_thread() is not threading.main_thread():
        return fn(*args)
    box = {}

    def target():
        try:
            box["value"] = fn(*args)
        except BaseException as exc:  # re-raised in the caller
            box["error"] = exc
    worker = threading.Thread(target=target, name="vcsampler-kernel", daemon=True)
    worker.start()
    while worker.is_alive():
        worker.join(0.05)
    if "error" in box:
        raise box["error"]
    return box.get("value")


@contextlib.contextmanager
def deferring():
    """SIGINT held back inside the block (from the main thread; elsewhere a no-op).

    Processes started inside begin with SIGINT *blocked* -- a signal mask survives fork and exec --,
    which a :class:`Pool`'s worker turns into "ignored" before it unblocks it, so a Ctrl-C while it
    starts up (imports) is dropped there.  This process does not lose a Ctrl-C that arrives meanwhile:
    a handler notes it, and when the block ends the signal is raised again under the handler that was
    in place before (Python's: ``KeyboardInterrupt`` right after the block)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    caught = []
    try:
        with _handler(signal.SIGINT, lambda signum, frame: caught.append(signum)):
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
            try:
                yield
            finally:
                signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})  # a pending one reaches the note-taker
    finally:
        if caught:
            signal.raise_signal(signal.SIGINT)


def _sigint_ignored():
    """SIGINT ignored inside the block (main thread only): for a few statements that must not be
    interrupted, where a Ctrl-C is already being handled."""
    return _handler(signal.SIGINT, signal.SIG_IGN)


class Pool(ProcessPoolExecutor):
    """A ``ProcessPoolExecutor`` of spawned workers that a Ctrl-C stops quietly.

    The workers are started with SIGINT blocked and then ignored (the submits that spawn them run
    under :func:`deferring`), so a worker that is importing or waiting for work prints no traceback; each task
    runs with Python's handler back in place, so a running task stops as any interrupted code does
    (its files removed by their writers); and once the pool is shut down with ``cancel_futures`` or left
    by an exception, a task a worker has already taken from the queue raises KeyboardInterrupt at once
    instead of running to its end, and the workers get a SIGINT of their own (a task one began after
    the Ctrl-C had passed it by stops too; idle workers ignore it).

    Parameters
    ----------
    max_workers : int
        Number of worker processes.
    initializer, initargs
        As for ``ProcessPoolExecutor``: run in each worker before its first task.
    """

    def __init__(self, max_workers: int, initializer=None, initargs=()):
        ctx = get_context("spawn")
        self._stop = ctx.Event()
        super().__init__(max_workers=max_workers, mp_context=ctx, initializer=_start_worker,
                         initargs=(self._stop, initializer, tuple(initargs)))

    def submit(self, fn, /, *args, **kwargs):
        with deferring():  # the first submits spawn the workers
            return super().submit(_call, fn, *args, **kwargs)

    def shutdown(self, wait=True, *, cancel_futures=False):
        if cancel_futures:
            with _sigint_ignored():  # a second Ctrl-C must not raise inside the stop event's shared lock
                self._stop.set()
            # a worker that began a task after the Ctrl-C had passed it by (it was idle, ignoring SIGINT,
            # and took a queued task before the stop event was set) gets its own SIGINT: running tasks stop,
            # idle workers ignore it
            for proc in list((getattr(self, "_processes", None) or {}).values()):
                try:
                    os.kill(proc.pid, signal.SIGINT)
                except (OSError, AttributeError, TypeError):  # already gone, or not started
                    pass
        super().shutdown(wait=wait, cancel_futures=cancel_futures)

    def __exit__(self, exc_type, exc, tb):
        self.shutdown(wait=True, cancel_futures=exc_type is not None)
        return False


_STOP = None  # in a worker of a Pool: the pool's stop event


def _start_worker(stop, initializer, initargs):
    global _STOP
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # started with SIGINT blocked (deferring): a Ctrl-C
    signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})  # meanwhile is dropped here
    _STOP = stop
    parent = multiprocessing.parent_process()
    if parent is not None:
        threading.Thread(target=_exit_when_orphaned, args=(parent.sentinel,), daemon=True,
                         name="vcsampler-parent-watch").start()
    if initializer is not None:
        initializer(*initargs)


def _exit_when_orphaned(sentinel) -> None:
    """In a Pool's worker: wait until the parent process has gone, then stop the running task as a
    Ctrl-C would (SIGINT to this process: a task's writers remove their files; an idle worker ignores
    it) and exit after at most :data:`ORPHAN_GRACE_S` seconds."""
    wait([sentinel])
    try:
        if _STOP is not None:
            _STOP.set()
        os.kill(os.getpid(), signal.SIGINT)
    finally:
        threading.Event().wait(ORPHAN_GRACE_S)
        os._exit(1)


def _call(fn, *args, **kwargs):
    """``fn(*args, **kwargs)`` in a Pool's worker, with Python's SIGINT handler while it runs.

    A task that Ctrl-C interrupts sets the pool's stop event itself: the worker takes the next queued
    task within milliseconds, before the parent has handled its own KeyboardInterrupt, and that task
    must not run to its end either."""
    if _STOP is not None and _STOP.is_set():
        raise KeyboardInterrupt("the run was interrupted")
    try:
        signal.signal(signal.SIGINT, signal.default_int_handler)
        return fn(*args, **kwargs)
    except BaseException as exc:  # KeyboardInterrupt, or one the task's code wrapped (Dr.Jit's RuntimeError)
        # SIGINT ignored before the stop event is touched: a second one (the pool's own, right after the
        # terminal's) raising inside the event's lock would leave that lock, which every worker and the
        # parent share, held for good -- and the whole pool hung on it
        signal.signal(signal.SIGINT, signal.SIG_IGN)
        if _STOP is not None and interrupted(exc):
            _STOP.set()
        raise
    finally:
        signal.signal(signal.SIGINT, signal.SIG_IGN)
