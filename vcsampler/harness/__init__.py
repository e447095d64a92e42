"""The sampler evaluation harness (``vcsampler eval``).

* :mod:`.scenes` -- the procedural test scenes as Mitsuba scene dicts.
* :mod:`.sources` -- scene sources: the built-in scenes and user scene files (checked, content-hashed).
* :mod:`.denoise` -- the error after Intel Open Image Denoise (optional pyoidn), with albedo and normal AOVs.
* :mod:`.entries` -- sampler entries ``"name:key=value"`` -> sampler plugin dicts; the default list.
* :mod:`.references` -- converged references, cached as EXR, with their own error estimate.
* :mod:`.metrics` -- error measures (pure numpy): MSE, relMSE, toroidal-Gaussian blurred MSE and
  blur gain, error spectrum, low-frequency fraction, tiling check, log-log slope, confidence intervals.
* :mod:`.bias` -- the bias check (pure numpy): the mean error over seeds per image block against the
  reference's own error, with variance floors for heavy tails, Holm over the report's cells.
* :mod:`.runner` -- the grid of renders in spawned processes or on a Dask cluster, cached per render
  (resumable; a lock file per task).
* :mod:`.sections` -- the report's sampler test battery and environment-lighting sections.
* :mod:`.report` -- CSVs, PNG plots, verdict and criteria tables, ``report.md``.
* :mod:`.pipeline` -- :func:`~.pipeline.evaluate`: render -> sections -> report.
"""
