"""Environment lighting with the dither array: lat-long maps, light sets, and their measurement.

* :mod:`.envmap` -- Mitsuba's lat-long convention, texel directions and solid angles, importance,
  EXR files, a procedural sky with a sun.
* :mod:`.lights` -- :func:`env_lights` (paper Section 6, Eq. 6 with exact inclusion probabilities and
  Horvitz-Thompson weights), the baselines, :class:`LightSet`, :func:`draw_lights`.
* :mod:`.measure` -- shading a scene with light sets (Mitsuba) and measuring their error against the
  map (``eval/envlights.py`` and the harness report's section); imported on demand.
"""
from ..io import write_png
from .lights import (
                     METHODS,
                     LightSet,
                     dither_lights,
                     dither_selection,
                     draw_lights,
                     env_lights,
                     iid_lights,
                     inclusion_probabilities,
                     independent_lights,
                     median_cut_lights,
)

__all__ = ["METHODS", "LightSet", "dither_lights", "dither_selection", "draw_lights", "env_lights", "iid_lights",
           "inclusion_probabilities", "independent_lights", "median_cut_lights", "write_png"]
