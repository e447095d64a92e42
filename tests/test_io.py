"""Files and argument checks shared by every part: atomic writes (with the umask's permissions), the
cache folder, RGB OpenEXR images, the one seed validator."""
import os
import stat
from pathlib import Path

import numpy as np
import pytest

from vcsampler import io
from vcsampler.validation import check_int, check_points, check_seed


@pytest.mark.parametrize("umask", [0o022, 0o002, 0o077])
def test_atomic_write_gives_the_permissions_of_open(tmp_path, umask):
    old = os.umask(umask)
    try:
        path = io.write_text(tmp_path / "sub" / "a.txt", "hello")
        with open(tmp_path / "plain.txt", "w") as f:
            f.write("x")
    finally:
        os.umask(old)
    assert path.read_text() == "hello"
    mode = stat.S_IMODE(path.stat().st_mode)
    assert mode == 0o666 & ~umask == stat.S_IMODE((tmp_path / "plain.txt").stat().st_mode)


def test_atomic_write_replaces_whole_files_and_cleans_up_on_error(tmp_path):
    path = tmp_path / "data.npy"
    io.write_npy(path, np.arange(5))
    np.testing.assert_array_equal(np.load(path), np.arange(5))

    def fail(tmp):
        with open(tmp, "w") as f:
            f.write("half")
        raise RuntimeError("interrupted")
    with pytest.raises(RuntimeError, match="interrupted"):
        io.atomic_write(path, fail)
    np.testing.assert_array_equal(np.load(path), np.arange(5))   # the old file is intact
    assert sorted(p.name for p in tmp_path.iterdir()) == ["data.npy"]   # no temporary file left


def test_cache_dir_follows_the_environment(tmp_path, monkeypatch):
    monkeypatch.setenv("VCSAMPLER_CACHE", str(tmp_path / "c"))
    assert io.cache_dir() == tmp_path / "c"
    import vcsampler
    assert vcsampler.cache_dir is io.cache_dir
    monkeypatch.delenv("VCSAMPLER_CACHE")
    assert io.cache_dir().parts[-2:] == (".cache", "vcsampler")


def test_rgb_exr_roundtrip_and_errors(tmp_path):
    img = np.random.default_rng(0).random((5, 7, 3)).astype(np.float32)
    path = io.write_rgb_exr(tmp_path / "i.exr", img)
    np.testing.assert_array_equal(io.read_rgb_exr(path), img)
    grey = img[..., :1]  # a monochrome film: written as grey RGB
    np.testing.assert_array_equal(io.read_rgb_exr(io.write_rgb_exr(tmp_path / "g.exr", grey)), np.repeat(grey, 3, 2))
    with pytest.raises(ValueError, match="shape"):
        io.write_rgb_exr(tmp_path / "two.exr", img[..., :2])
    with pytest.raises(FileNotFoundError, match="does not exist"):
        io.read_rgb_exr(tmp_path / "missing.exr")
    (tmp_path / "junk.exr").write_bytes(b"no")
    with pytest.raises(ValueError, match="not a readable OpenEXR"):
        io.read_rgb_exr(tmp_path / "junk.exr", "picture")
    with pytest.raises(ValueError, match="must end in .png"):
        io.write_png(tmp_path / "p.jpg", np.zeros((2, 2, 3), np.uint8))


def test_one_seed_validator():
    assert check_seed(3) == 3 and check_seed(np.int64(5)) == 5 and type(check_seed(np.int64(5))) is int
    for bad in (-1, 1.0, True, "2", None):
        with pytest.raises(ValueError, match=r"seed must be an integer >= 0, got"):
            check_seed(bad)
    with pytest.raises(ValueError, match=r"count must be an integer in \[0, 4\], got 5"):
        check_int(5, "count", 0, 4)
    with pytest.raises(ValueError, match=r"\(n, 2\)"):
        check_points(np.zeros((3, 3)))
    assert check_points([[0.5, 1.5]], torus=False).shape == (1, 2)


def test_numbers_are_numbers_and_counts_are_checked():
    """check_number refuses strings as check_int does; max_spacing / frequency_unit check their n;
    thresholds takes a RankMask and refuses what is not a rank mask."""
    import vcsampler
    from vcsampler.points import analysis
    from vcsampler.validation import check_number
    for bad in ("1", b"1", True):
        with pytest.raises(ValueError, match="sigma must be a finite number"):
            check_number(bad, "sigma", 0, open_low=True)
    assert check_number(np.float32(1.5), "sigma") == 1.5
    for bad in (0, -1, 1.5):
        with pytest.raises(ValueError, match="n must be an integer >= 1"):
            analysis.max_spacing(bad)
    assert analysis.frequency_unit(np.int64(16)) == 2.0
    mask = vcsampler.cached_mask(8)
    np.testing.assert_array_equal(vcsampler.thresholds(mask), mask.thresholds())
    with pytest.raises(ValueError, match="permutation"):
        vcsampler.thresholds(np.array([[0, 1], [2, 7]]))
    import vcsampler.mask
    assert vcsampler.mask._atomic_write is vcsampler.io.atomic_write  # the 0.1.0 name, one release


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="needs Linux's /proc")
def test_an_output_folder_that_takes_no_files_is_refused_up_front():
    """os.access says yes to root everywhere: a folder of a virtual file system (/proc) is probed
    with a temporary file, so the path is refused before any work (it failed after the work)."""
    with pytest.raises(ValueError, match=r"-o '/proc/m.exr' cannot be written: '/proc' does not take new files"):
        io.check_output("/proc/m.exr", "-o")
    with pytest.raises(ValueError, match="does not take new files"):
        io.check_output_dir("/proc/newdir", "-o")
