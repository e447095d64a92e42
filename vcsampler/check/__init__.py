"""The statistical test battery for samplers (``vcsampler check``).

* :mod:`.battery` -- the statistics on raw sample values (numpy and scipy only): the tests,
  Holm's procedure and effect sizes, :class:`BatteryReport` and :func:`summary_markdown`.
* :mod:`.draw` -- the Mitsuba glue: draw a sampler's values as the wavefront integrator does, check
  its contract (replay, clone, recompilation) and run the battery (:func:`check_sampler`).
"""
from ..points.analysis import diaphony_sq
from .battery import (
                      ALPHA,
                      EFFECT_MASS,
                      FAIL,
                      FAMILIES,
                      INFO,
                      PASS,
                      BatteryReport,
                      TestResult,
                      alignment_offsets,
                      consecutive_seed_correlations,
                      detection_power,
                      discrepancy_02_reference,
                      finalize,
                      holm,
                      ks_distance,
                      l2_star_discrepancy_sq,
                      l2_star_iid_expectation,
                      neighbour_correlations,
                      pair_tables,
                      pairs_of_pattern,
                      run_battery,
                      seed_correlations,
                      seed_t_test,
                      summary_markdown,
)
from .draw import (
                      DEFAULT_PATTERN,
                      check_sampler,
                      check_sampler_object,
                      check_samplers,
                      draw_pattern,
                      draw_samples,
                      load_sampler,
                      sampler_dict,
)

__all__ = ["ALPHA", "DEFAULT_PATTERN", "EFFECT_MASS", "FAIL", "FAMILIES", "INFO", "PASS", "BatteryReport",
           "TestResult", "alignment_offsets", "check_sampler", "check_sampler_object", "check_samplers",
           "consecutive_seed_correlations", "detection_power", "diaphony_sq", "discrepancy_02_reference",
           "draw_pattern", "draw_samples", "finalize", "holm", "ks_distance", "l2_star_discrepancy_sq",
           "l2_star_iid_expectation", "load_sampler", "neighbour_correlations", "pair_tables", "pairs_of_pattern",
           "run_battery", "sampler_dict", "seed_correlations", "seed_t_test", "summary_markdown"]
