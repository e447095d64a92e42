"""The reproduction pipeline end to end on a small mask (the 512^2 run is ``vcsampler paper``)."""
import re

import numpy as np
import pytest

import vcsampler as vc
from vcsampler import paper
from vcsampler.cli import main
from vcsampler.points import relative_radius


@pytest.fixture(scope="module")
def small_run(tmp_path_factory):
    out = tmp_path_factory.mktemp("paper")
    cfg = paper.PaperConfig.quick(size=64, sigmas=(1.5, 6.0))
    return out, paper.reproduce(out, cfg, log=lambda *a: None)


@pytest.mark.slow
def test_files_written(small_run):
    out, res = small_run
    names = sorted(p.name for p in out.iterdir())
    assert names == ["figure1.png", "figure2.png", "figure3.png", "figure4.png", "figure5.png", "report.md",
                     "table1.csv"]
    for p in out.glob("*.png"):
        assert p.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n" and p.stat().st_size > 5000


def test_counts_keep_the_papers_densities():
    assert paper.PaperConfig().counts() == paper.PAPER_COUNTS
    c = paper.PaperConfig(size=64).counts()
    assert c == (16, 64, 205, 410, 819)


@pytest.mark.slow
def test_report_numbers_are_computed(small_run):
    out, res = small_run
    text = (out / "report.md").read_text()
    row = next(line for line in text.splitlines() if line.startswith("| VC |"))
    got = [float(v) for v in re.findall(r"\| ([0-9.]+) ±", row)]
    counts = paper.PaperConfig(size=64).counts()
    want = [np.mean([relative_radius(vc.threshold(vc.cached_mask(64, 1.5, s), c)) for s in (0, 1)]) for c in counts]
    np.testing.assert_allclose(got, want, atol=5e-4)
    # BC row from the same seeds and rule
    bc = [vc.best_candidate(max(counts), seed=s) for s in (0, 1)]
    row = next(line for line in text.splitlines() if line.startswith("| BC |"))
    got = [float(v) for v in re.findall(r"\| ([0-9.]+) ±", row)]
    np.testing.assert_allclose(got, [np.mean([relative_radius(b[:c]) for b in bc]) for c in counts], atol=5e-4)
    assert "[0.42]" in text and "Differences from the paper" in text
    assert "Run by `vcsampler.paper.reproduce` (Python)" in text
    # table1.csv: the same numbers as the report's VC row
    import csv
    rows = list(csv.DictReader((out / "table1.csv").open()))
    assert [r["method"] for r in rows[::len(counts)]] == ["BC", "VC", "binned BC", "white noise"]
    vc_rows = [r for r in rows if r["method"] == "VC"]
    np.testing.assert_allclose([float(r["rho_mean"]) for r in vc_rows], want, atol=5e-6)
    assert [int(r["points"]) for r in vc_rows] == list(counts) and vc_rows[-1]["paper_rho"] == "0.42"


@pytest.mark.slow
def test_adaptive_figures_track_importance(small_run):
    _, res = small_run
    for v in res["figures"]["figure3"].values():
        # thresholding is exact per constant tile; the ramp varies inside a tile, and at 1/64 of a
        # 16 x 64 image only ~16 samples remain, so allow 2 % plus two samples
        assert abs(v["count"] - v["expected"]) <= 0.02 * v["expected"] + 2
    diag = res["figures"]["figures45"]["diagonal"]
    assert diag["correlation"] > 0.7


def test_cached_best_candidate_prefix(tmp_path, monkeypatch):
    monkeypatch.setenv("VCSAMPLER_CACHE", str(tmp_path))
    a = paper.cached_best_candidate(300, 7)
    b = paper.cached_best_candidate(120, 7)  # served from the 300-point file
    np.testing.assert_array_equal(b, a[:120])
    np.testing.assert_array_equal(a, vc.best_candidate(300, seed=7))


def test_cli_records_its_command_line(tmp_path, monkeypatch):
    """``vcsampler paper`` hands reproduce() the exact command line it was given."""
    seen = {}
    monkeypatch.setattr(paper, "reproduce", lambda out, cfg, command=None: seen.update(command=command))
    assert main(["paper", "-o", str(tmp_path / "p dir"), "--quick", "--size", "64", "-j", "1"]) == 0
    assert seen["command"] == f"vcsampler paper -o '{tmp_path / 'p dir'}' --quick --size 64 -j 1"


def test_cli_rejects_bad_size(tmp_path, capsys):
    assert main(["paper", "-o", str(tmp_path / "x"), "--quick", "--size", "8"]) == 2
    assert "size" in capsys.readouterr().err


def test_paper_options_are_checked_before_anything_is_written(tmp_path, capsys):
    """Out-of-range options are one line naming the option, and no output folder is made."""
    from vcsampler.cli import main
    out = tmp_path / "paper"
    for args, line in ((["--size", "1"], "--size must be an integer >= 16, got 1"),
                       (["--instances", "0"], "--instances must be an integer >= 1, got 0"),
                       (["--size", "100000"], "--size: at most 2**31 cells"),
                       (["--initial-density", "0.9"], "--initial-density must be in (0, 0.5), got 0.9")):
        assert main(["paper", "-o", str(out), *args]) == 2, args
        assert line in capsys.readouterr().err, args
        assert not out.exists(), args
