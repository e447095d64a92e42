"""Renders that Ctrl-C interrupted.

On SIGINT Mitsuba's integrators wind the render down ("Received interrupt signal, winding down..") and
``mi.render`` returns normally -- in scalar variants with the blocks not yet rendered left black, in the
JIT variants after the kernel completes -- and Python's own handler may not see the signal (where it
does, its KeyboardInterrupt comes out of ``mi.render`` wrapped in Dr.Jit's RuntimeError).  An image
like that must not be measured, cached or written as a result: :func:`render` raises
``KeyboardInterrupt`` instead, which the command line turns into a non-zero exit.
"""
from __future__ import annotations


def render(scene, integrator=None, **kwargs):
    """``mi.render(scene, integrator=integrator, **kwargs)``; raises ``KeyboardInterrupt`` when a SIGINT
    stopped the integrator during the render (``Integrator.should_stop()``, which the next render resets)."""
    import mitsuba as mi
    try:
        img = (mi.render(scene, integrator=integrator, **kwargs) if integrator is not None
               else mi.render(scene, **kwargs))
    except RuntimeError as exc:  # Python's own KeyboardInterrupt, raised inside Dr.Jit's custom op, comes wrapped
        if _interrupted(exc):
            raise KeyboardInterrupt("the render was interrupted (SIGINT)") from None
        raise
    used = integrator if integrator is not None else scene.integrator()
    if used is not None and used.should_stop():
        raise KeyboardInterrupt("the render was interrupted (SIGINT)")
    return img


def _interrupted(exc) -> bool:
    """Whether a KeyboardInterrupt is among the causes of ``exc``."""
    seen = set()
    while exc is not None and id(exc) not in seen:
        if isinstance(exc, KeyboardInterrupt):
            return True
        seen.add(id(exc))
        exc = exc.__cause__ or exc.__context__
    return False
