"""Shared test setup: a mask cache inside the checkout (reused across runs), a safe Mitsuba variant."""
import os
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
os.environ.setdefault("VCSAMPLER_CACHE", str(ROOT / ".cache" / "masks"))


@pytest.fixture(scope="session")
def mi_variant():
    """The Mitsuba variant tests render with (``llvm_ad_rgb`` when LLVM >= 17, else ``scalar_rgb``)."""
    import vcsampler
    return vcsampler.variant()
