"""``vcsampler mask``: writes a loadable mask (and a PNG), refuses bad arguments with exit status 2."""
import numpy as np
import pytest

from vcsampler.cli import main
from vcsampler.masks import load_mask, void_and_cluster


def test_mask_command_writes_exr_and_plot(tmp_path, capsys):
    out = tmp_path / "m.exr"
    assert main(["mask", "--size", "32", "--sigma", "1.5", "--seed", "4", "-o", str(out), "--plot"]) == 0
    mask = load_mask(out)
    assert np.array_equal(mask.ranks, void_and_cluster(32, 1.5, 4))
    assert (mask.sigma, mask.seed) == (1.5, 4)
    png = out.with_suffix(".png")
    assert png.exists() and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    assert "wrote" in capsys.readouterr().out


def test_mask_command_non_square_npy(tmp_path):
    out = tmp_path / "m.npy"
    assert main(["mask", "--size", "16", "24", "-o", str(out)]) == 0
    assert load_mask(out).shape == (16, 24)


@pytest.mark.parametrize("args,needle", [
    (["--size", "1"], "shape"), (["--sigma", "0"], "sigma"), (["--initial-density", "0.7"], "initial_density"),
    (["--seed", "-2"], "seed"), (["-o", "mask.png"], "output"), (["--size", "4", "4", "4"], "size"),
])
def test_mask_command_bad_arguments(tmp_path, capsys, args, needle):
    argv = ["mask", "-o", str(tmp_path / "m.exr"), *args]
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "error" in err and needle in err
    assert not (tmp_path / "m.exr").exists()
