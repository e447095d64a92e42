"""The harness report's extra sections: the sampler test battery table and the environment lights."""
import json
import math
import os
import re

import pytest

from vcsampler.harness import pipeline, runner, sections

SAMPLERS = ("independent", "stratified")
BATTERY_SEEDS = 8          # tiny: only the table's shape and its agreement with check_sampler are tested
ENV = {"size": 16, "seeds": 2, "mc_spp": 8, "counts": (16, 64)}


def _section(text, title):
    start = text.index(title)
    nxt = text.find("\n## ", start + 1)
    return text[start:nxt if nxt >= 0 else None]


def _table(sec):
    rows = [ln for ln in sec.splitlines() if ln.startswith("|")]
    return [[c.strip() for c in ln.strip("|").split("|")] for ln in rows if not set(ln) <= set("|-: ")]


@pytest.mark.slow
def test_report_has_battery_and_envlight_sections(mi_variant, tmp_path):
    from vcsampler.check import BatteryReport, check_sampler, summary_markdown
    from vcsampler.envlight import measure
    cfg = runner.EvalConfig(scenes=("envmap",), samplers=SAMPLERS, spp=(1, 4), seeds=2, size=16, ref_spp=64,
                            out=str(tmp_path / "out"), cache=str(tmp_path / "cache"), jobs=2, progress=False,
                            battery=True, envlights=True,
                            extra={"battery_seeds": BATTERY_SEEDS, "envlight_settings": ENV})
    data, path = pipeline.evaluate(cfg)
    text = path.read_text()

    # battery: a row per test family, a column per evaluated sampler, equal to check_sampler run here
    sec = _section(text, "## Sampler test battery")
    assert "FAIL" in sec and "docs/check.md" in sec
    tab = _table(sec)
    assert tab[0] == ["test", *SAMPLERS]
    reps = [BatteryReport.from_dict(d) for d in data["sections"]["battery"]["reports"].values()]
    fams = [f for f in dict.fromkeys(f for r in reps for f in r.summary())]
    assert [row[0] for row in tab[1:]] == fams + ["verdict"]
    direct = [check_sampler(s, spp=16, dims=16, seeds=BATTERY_SEEDS, width=8, height=8, name=s) for s in SAMPLERS]
    assert summary_markdown(direct) in sec

    # env lights: the numbers of the section are those of the library function called directly
    sec = _section(text, "## Environment lighting")
    assert "section above" in sec
    results, _ = measure.run_measurements(ENV["size"], ENV["seeds"], ENV["mc_spp"], ENV["counts"])
    rows = [r for r in _table(sec) if r[0] in measure.MAPS]
    assert len(rows) == len(results) * len(ENV["counts"])
    labels = [v[0] for v in measure.VARIANTS]
    want = {(res["map"], r["count"], r["method"]): r["rmse_ref"] for res in results for r in res["rows"]}
    for row in rows:
        for m, cell in zip(labels, row[2:]):
            got = float(cell.split("±")[0])
            # printed with 4 significant digits: agreement to 1e-3 relative (same code, same seeds)
            assert math.isclose(got, want[(row[0], int(row[1]), m)], rel_tol=1e-3)
        d, iid, ind = (want[(row[0], int(row[1]), m)] for m in ("dither", "iid", "independent"))
        assert math.isclose(float(row[-2]), iid / d, abs_tol=0.006)
        assert math.isclose(float(row[-1]), ind / d, abs_tol=0.006)
    assert "no 256-light row" in sec   # counts 16/64 only: the target line says so, no made-up verdict

    # cached: a second run recomputes nothing (the files are there, keyed by entry, settings, code)
    files = sorted(p for p in (tmp_path / "cache").rglob("*.json") if p.parent.name in ("battery", "envlights"))
    assert len(files) == len(SAMPLERS) + 1
    stamp = [p.stat().st_mtime_ns for p in files]
    again = sections.compute(cfg)
    assert [p.stat().st_mtime_ns for p in files] == stamp
    assert again["battery"]["reports"] == json.loads(json.dumps(data["sections"]["battery"]["reports"]))


def test_sections_off_and_without_envmap(mi_variant, tmp_path):
    cfg = runner.EvalConfig(scenes=("soft_shadow",), samplers=("independent",), spp=(1,), seeds=1, size=16,
                            ref_spp=64, out=str(tmp_path / "o"), cache=str(tmp_path / "c"), progress=False,
                            battery=False, envlights=True)
    got = sections.compute(cfg)
    assert got == {"battery": None, "envlights": None}   # envlights only with the envmap scene


def test_a_crashing_task_does_not_kill_the_others():
    # os._exit kills its worker (as a segfaulting sampler would); the others still give results
    tasks = {"crash": (os._exit, (3,)), "a": (math.sqrt, (4.0,)), "b": (math.sqrt, (9.0,)),
             "err": (math.sqrt, (-1.0,))}
    done, errors = sections.run_isolated(tasks, 2)
    assert done == {"a": 2.0, "b": 3.0}
    assert set(errors) == {"crash", "err"}
    assert "died" in errors["crash"] and re.search("ValueError", errors["err"])


def test_settings_checks():
    assert sections.battery_seeds(True) == 60 and sections.battery_seeds(False) == 200
    assert sections.envlight_settings(False)["size"] == 96
    with pytest.raises(ValueError, match="battery seeds"):
        sections.battery_seeds(True, 1)
    with pytest.raises(ValueError, match="unknown keys"):
        sections.envlight_settings(True, {"sise": 8})


def test_cli_switches(mi_variant, tmp_path):
    import argparse

    from vcsampler.cli import evaluate
    p = argparse.ArgumentParser()
    evaluate.add_arguments(p)
    base = ["-o", str(tmp_path), "--scenes", "envmap", "--samplers", "independent", "-j", "1"]
    on = evaluate.config_from_args(p.parse_args(base + ["--quick"]))
    assert on.battery and on.envlights and on.quick and on.jobs == 1
    off = evaluate.config_from_args(p.parse_args(base + ["--no-battery", "--no-envlights"]))
    assert not off.battery and not off.envlights
