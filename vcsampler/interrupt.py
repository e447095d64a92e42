"""Renders that Ctrl-C interrupted.

On SIGINT Mitsuba's integrators wind the render down ("Received interrupt signal, winding down..") and
``mi.render`` returns normally -- in scalar variants with the blocks not yet rendered left black, in the
JIT variants after the kernel completes -- and Python's own handler never sees the signal.  An image
like that must not be measured, cached or written as a result: :func:`render` raises
``KeyboardInterrupt`` instead, which the command line turns into a non-zero exit.
"""
from __future__ import annotations


def render(scene, integrator=None, **kwargs):
    """``mi.render(scene, integrator=integrator, **kwargs)``; raises ``KeyboardInterrupt`` when a SIGINT
    stopped the integrator during the render (``Integrator.should_stop()``, which the next render resets)."""
    import mitsuba as mi
    img = mi.render(scene, integrator=integrator, **kwargs) if integrator is not None else mi.render(scene, **kwargs)
    used = integrator if integrator is not None else scene.integrator()
    if used is not None and used.should_stop():
        raise KeyboardInterrupt("the render was interrupted (SIGINT)")
    return img
