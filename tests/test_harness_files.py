"""User scene files in the harness: checks, cache keys, example scenes, CLI errors, reproducibility."""
import hashlib
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from vcsampler.harness import references, runner, sources

ROOT = Path(__file__).resolve().parents[1]
SCENES = ROOT / "scenes"
#: the example scene files are part of the checkout, not of the installed package (scripts/check_wheel.sh)
needs_examples = pytest.mark.skipif(not (SCENES / "textured_torus.xml").exists(),
                                    reason="the example scenes/ of the checkout are not beside the tests")

FILM = '<film type="hdrfilm"><integer name="width" value="40"/><integer name="height" value="20"/></film>'
SENSOR = ('<sensor type="perspective"><transform name="to_world"><lookat origin="0,1,4" target="0,0,0" '
          f'up="0,1,0"/></transform>{FILM}</sensor>')


def _xml(body: str) -> str:
    return f'<scene version="3.0.0">{body}</scene>'


def _two_lights(folder: Path, integrator: str = "path") -> Path:
    """A scene file with two area lights and a constant environment (emitter order matters)."""
    body = (f'<integrator type="{integrator}"/>' + SENSOR +
            '<shape type="rectangle"><transform name="to_world"><rotate x="1" angle="-90"/><scale value="3"/>'
            '</transform></shape>'
            '<shape type="sphere"><point name="center" x="-1" y="1.2" z="0"/><float name="radius" value="0.3"/>'
            '<emitter type="area"><rgb name="radiance" value="8, 6, 4"/></emitter></shape>'
            '<shape type="sphere"><point name="center" x="1" y="0.8" z="0.5"/><float name="radius" value="0.2"/>'
            '<emitter type="area"><rgb name="radiance" value="3, 6, 9"/></emitter></shape>'
            '<emitter type="constant"><rgb name="radiance" value="0.2"/></emitter>')
    path = folder / "two_lights.xml"
    path.write_text(_xml(body))
    return path


@needs_examples
def test_example_scenes_prepare_with_their_files(mi_variant):
    torus = sources.prepare_file(sources.SceneSpec(str(SCENES / "textured_torus.xml")), 64, mi_variant)
    assert torus.resolution == (64, 48)  # 320x240 film: width 64, aspect kept
    assert {Path(f).name for f in torus.files} == {"textured_torus.xml", "torus.ply", "rings.png"}
    blob = sources.prepare_file(sources.SceneSpec(str(SCENES / "glossy_envmap.xml")), 32, mi_variant)
    assert {Path(f).name for f in blob.files} == {"glossy_envmap.xml", "materials.xml", "blob.obj", "sky.exr"}
    assert blob.resolution == (32, 32)
    rough = sources.prepare_file(sources.SceneSpec(str(SCENES / "glossy_envmap.xml"), (("roughness", "0.4"),)),
                                 32, mi_variant)
    assert rough.key != blob.key  # the parameters are part of the key
    # scene_source: a file as prepare_file prepares it, a built-in name, one line for anything else
    assert sources.scene_source(str(SCENES / "textured_torus.xml"), 64, mi_variant).key == torus.key
    assert isinstance(sources.scene_source("cornell", 32, mi_variant), sources.BuiltinScene)
    with pytest.raises(ValueError, match="scene must be one of"):
        sources.scene_source("nope", 32, mi_variant)


@needs_examples
@pytest.mark.parametrize("name", sorted(str(p.relative_to(SCENES)) for p in SCENES.glob("**/*.xml")
                                        if p.name != "materials.xml"))
def test_shipped_scene_files_render(mi_variant, name):
    """Every scene file in scenes/ (the examples and the held-out scenes of docs/rotations.md) loads through
    the harness and renders a finite image with light in it, with the default vcsampler at 16 px, 2 spp."""
    import mitsuba as mi
    scene = sources.prepare_file(sources.SceneSpec(str(SCENES / name)), 16, mi_variant)
    loaded = scene.load({"type": "vcsampler", "sample_count": 2})
    img = np.asarray(mi.render(loaded, seed=0, spp=2))
    assert img.shape[:2] == scene.resolution[::-1] and np.isfinite(img).all() and img.mean() > 0


@needs_examples
def test_example_assets_are_what_the_script_writes(tmp_path):
    sys.path.insert(0, str(SCENES))
    try:
        import make_assets
    finally:
        sys.path.remove(str(SCENES))
    make_assets.main(tmp_path)
    for name in ("torus.ply", "blob.obj", "grass.ply", "smoke.vol"):
        assert (tmp_path / name).read_bytes() == (SCENES / "assets" / name).read_bytes(), name
    import matplotlib.image as mpimg

    from vcsampler.io import read_rgb_exr
    np.testing.assert_array_equal(mpimg.imread(tmp_path / "rings.png"), mpimg.imread(SCENES / "assets" / "rings.png"))
    for name in ("sky.exr", "sun_sky.exr"):
        np.testing.assert_array_equal(read_rgb_exr(tmp_path / name), read_rgb_exr(SCENES / "assets" / name))



@needs_examples
@pytest.mark.parametrize("name", sorted(str(f.relative_to(SCENES)) for f in SCENES.rglob("*.xml")
                                        if f.name != "materials.xml"))
def test_every_shipped_scene_file_renders(mi_variant, name):
    """Each scene file in scenes/ (the examples and the held-out scenes) passes the harness's checks and
    renders a finite, non-black image with the sampler at a small size."""
    import mitsuba as mi
    fs = sources.prepare_file(sources.SceneSpec(str(SCENES / name)), 16, mi_variant)
    img = np.array(mi.render(fs.load({"type": "vcsampler", "sample_count": 4}), spp=4, seed=1))
    assert np.isfinite(img).all() and img.mean() > 1e-3, (name, float(img.mean()))

@needs_examples
def test_key_follows_every_file_the_scene_reads(mi_variant, tmp_path):
    for name in ("materials.xml", "glossy_envmap.xml"):
        shutil.copy(SCENES / name, tmp_path / name)
    shutil.copytree(SCENES / "assets", tmp_path / "assets")
    spec = sources.SceneSpec(str(tmp_path / "glossy_envmap.xml"))
    base = sources.prepare_file(spec, 16, mi_variant)
    assert base.key == sources.prepare_file(spec, 16, mi_variant).key
    keys = {base.key}
    # an included file, a loaded mesh, the film size, a crop, the variant: each changes the key
    (tmp_path / "materials.xml").write_text((tmp_path / "materials.xml").read_text().replace("0.6", "0.5"))
    keys.add(sources.prepare_file(spec, 16, mi_variant).key)
    with open(tmp_path / "assets" / "blob.obj", "a") as f:
        f.write("# changed\n")
    keys.add(sources.prepare_file(spec, 16, mi_variant).key)
    keys.add(sources.prepare_file(spec, 24, mi_variant).key)
    keys.add(sources.prepare_file(sources.SceneSpec(spec.path, crop=(0, 0, 8, 8)), 16, mi_variant).key)
    keys.add(sources.prepare_file(spec, 16, "scalar_rgb").key)
    assert len(keys) == 6


@needs_examples
def test_loaded_file_scene_has_the_harness_sampler_and_film(mi):
    fs = sources.prepare_file(sources.SceneSpec(str(SCENES / "textured_torus.xml"), film=(24, 16), crop=(4, 2, 12, 10)),
                              64, mi.variant())
    sc = fs.load({"type": "stratified", "sample_count": 9, "jitter": False})
    sampler = sc.sensors()[0].sampler()
    assert sampler.sample_count() == 9 and "Stratified" in sampler.class_name()
    img = np.array(mi.render(sc, spp=9, seed=0))
    assert img.shape == (10, 12, 3) and fs.resolution == (12, 10) and np.isfinite(img).all()
    # relative paths resolve against the scene's folder, wherever the process runs
    assert all(Path(f).is_absolute() for f in fs.files)


@needs_examples
def test_scalar_renders_of_any_film_take_every_seed(mi, tmp_path):
    """In scalar variants the harness lowers the integrator's block size to a power of two that tiles the
    rendered film (64x48: 16; a 12x10 crop: 2), so the screen-space samplers take every render seed
    there (Mitsuba's default 32 left blocks past the film: seed 1 was refused); the built-in scenes too."""
    from vcsampler.samplers.binding import tiling_block_size
    assert (tiling_block_size(64, 48), tiling_block_size(65, 33), tiling_block_size(64, 64, 8)) == (16, 1, 8)
    previous = mi.variant()
    try:
        mi.set_variant("scalar_rgb")
        assert sources.scalar_block_size((64, 48)) == 16 and sources.scalar_block_size((12, 10), 3) == 2
        fs = sources.prepare_file(sources.SceneSpec(str(SCENES / "textured_torus.xml"), film=(24, 16),
                                                    crop=(4, 2, 12, 10)), 64, "scalar_rgb")
        sc = fs.load({"type": "vcsampler", "sample_count": 2})
        imgs = [np.array(mi.render(sc, spp=2, seed=s)) for s in (0, 1)]
        assert imgs[0].shape == (10, 12, 3) and not np.array_equal(imgs[0], imgs[1])
        box = sources.BuiltinScene("cornell", 24, "scalar_rgb").load({"type": "vcsampler", "sample_count": 2}, None)
        assert np.isfinite(np.array(mi.render(box, spp=2, seed=3))).all()
        # the block size is part of the cache keys of scalar renders (it changes seeded samplers' images)
        assert sources.BuiltinScene("cornell", 24, "scalar_rgb").key.endswith("_b8")
        spec = sources.SceneSpec(str(SCENES / "textured_torus.xml"), film=(24, 16))
        assert sources.prepare_file(spec, 64, "scalar_rgb").key != \
            sources.prepare_file(sources.SceneSpec(spec.path, film=(32, 16)), 64, "scalar_rgb").key
        # the particle tracer has no block_size: left alone (and Mitsuba's samplers render it)
        pt = _two_lights(tmp_path, "ptracer")
        sources.prepare_file(sources.SceneSpec(str(pt), film=(24, 16)), 64, "scalar_rgb")
    finally:
        mi.set_variant(previous)
    assert sources.scalar_block_size((64, 48)) is None  # JIT variants: left as it is


@pytest.mark.parametrize("body, message", [
    ('<integrator type="path"/><shape type="sphere"/>', "no <sensor>"),
    (SENSOR + '<shape type="sphere"/>', "no <integrator>"),
    ('<integrator type="path"/><sensor type="perspective"/>', "the sensor has no <film>"),
    ('<integrator type="path"/>' + SENSOR + '<include filename="missing.xml"/>',
     'included file "missing.xml" not found'),
    ('<integrator type="path"/>' + SENSOR + '<shape type="ply"><string name="filename" value="nope.ply"/></shape>',
     "nope.ply"),
    ('<integrator type="path"/>' + SENSOR + '<shape type="sphere">', "Parsing of XML file"),
    ('<integrator type="path"/>' + SENSOR + '<shape type="sphere"><float name="radiuss" value="1"/></shape>',
     'Found 1 unreferenced property in shape plugin of type "sphere": - float "radiuss": 1'),
])
def test_cli_rejects_a_broken_scene_file_in_one_line(mi_variant, tmp_path, capsys, body, message):
    from vcsampler.cli import main
    path = tmp_path / "s.xml"
    path.write_text(_xml(body) if not body.endswith('"sphere">') else f'<scene version="3.0.0">{body}')
    out = tmp_path / "out"
    assert main(["eval", "-o", str(out), "--scene", str(path), "--samplers", "independent", "--no-progress"]) == 2
    err = capsys.readouterr().err.strip()
    assert len(err.splitlines()) == 1 and message in err and "Traceback" not in err, err
    assert not out.exists()  # nothing written


def test_cli_checks_the_users_reference(mi_variant, tmp_path, capsys):
    from vcsampler.cli import main
    from vcsampler.io import write_rgb_exr
    scene = _two_lights(tmp_path)
    out = tmp_path / "out"
    args = ["eval", "-o", str(out), "--scene", str(scene), "--samplers", "independent", "--size", "16",
            "--no-progress"]
    write_rgb_exr(tmp_path / "right.exr", np.zeros((8, 16, 3), np.float32))   # film 16x8 with --size 16
    write_rgb_exr(tmp_path / "small.exr", np.zeros((4, 4, 3), np.float32))
    nan = np.zeros((8, 16, 3), np.float32)
    nan[1, 2, 0] = np.nan
    write_rgb_exr(tmp_path / "nan.exr", nan)
    assert main([*args, "--reference", str(tmp_path / "small.exr")]) == 2
    assert main([*args, "--reference", str(tmp_path / "nan.exr")]) == 2
    assert main([*args, "--reference", str(tmp_path / "nope.exr")]) == 2
    assert main([*args, "-D", "nosuch=1"]) == 2
    assert main([*args[:-3], "--size", "16", "24", "--scenes", "cornell", "--no-progress"]) == 2
    assert main([*args, "--crop", "10", "0", "8", "8"]) == 2
    err = capsys.readouterr().err.splitlines()
    assert len(err) == 6
    assert "is 4x4 px but scene 'two_lights' renders 16x8 px" in err[0]
    assert "1 NaN or infinite values" in err[1] and "does not exist" in err[2]
    assert "nosuch" in err[3] and "built-in scenes are square" in err[4] and "--crop" in err[5]
    assert not out.exists()
    spec = sources.SceneSpec(str(scene), reference=str(tmp_path / "right.exr"))
    cfg = runner.EvalConfig(scenes=(), scene_files=(spec,),
                            samplers=("independent",), spp=(1,), seeds=1, size=16, ref_spp=64,
                            out=str(out), cache=str(tmp_path / "cache"))
    src = runner.scene_sources(cfg)[0]
    assert src.resolution == (16, 8) and references.check_user_reference(src).shape == (8, 16, 3)


def test_harness_loaders_load_serially(mi, monkeypatch, tmp_path):
    """Both loaders ask Mitsuba for a serial load (parallel loading orders the emitters at random)."""
    import mitsuba.parser as mp
    calls = []
    real_dict, real_inst = mi.load_dict, mp.instantiate

    def spy_dict(d, *a, **kw):
        calls.append(("dict", kw.get("parallel", True)))
        return real_dict(d, *a, **kw)

    def spy_inst(config, state):
        calls.append(("file", config.parallel))
        return real_inst(config, state)
    monkeypatch.setattr(mi, "load_dict", spy_dict)
    monkeypatch.setattr(mp, "instantiate", spy_inst)
    sources.BuiltinScene("soft_shadow", 16, mi.variant()).load({"type": "independent", "sample_count": 1}, tmp_path)
    fs = sources.prepare_file(sources.SceneSpec(str(_two_lights(tmp_path))), 16, mi.variant())
    fs.load({"type": "independent", "sample_count": 1})
    assert ("dict", False) in calls and ("file", False) in calls
    assert ("dict", True) not in calls and ("file", True) not in calls


_RENDER = """
import hashlib, sys
import numpy as np
import vcsampler, mitsuba as mi
vcsampler.variant()
from vcsampler.harness import sources
h = hashlib.sha256()
for path in sys.argv[1:]:
    fs = sources.prepare_file(sources.SceneSpec(path), 24, mi.variant())
    for name in ("independent", "bestcandidate"):  # the second load follows renders in this process
        with sources.render_threads():
            sc = fs.load({"type": name, "sample_count": 4})
            for s in range(3):
                h.update(np.array(mi.render(sc, spp=4, seed=s)).tobytes())
print(h.hexdigest())
"""


@pytest.mark.slow
@needs_examples
def test_renders_are_bit_identical_in_fresh_processes(mi_variant, tmp_path):
    """Two area lights and a constant environment; a PLY mesh with a texture (the torus example); path
    tracing: every fresh process renders the same bits for the same seeds.  Emitter order, Dr.Jit's
    thread split and Mitsuba's mesh merging each made this fail before."""
    scenes = [str(_two_lights(tmp_path)), str(SCENES / "textured_torus.xml")]
    digests = set()
    for _ in range(4):
        res = subprocess.run([sys.executable, "-c", _RENDER, *scenes], capture_output=True, text=True,
                             timeout=300, cwd=tmp_path)
        assert res.returncode == 0, res.stderr[-2000:]
        digests.add(res.stdout.strip().splitlines()[-1])
    assert len(digests) == 1


def test_render_threads_repeat_renders_bit_for_bit(mi, tmp_path):
    """Within a process too: many renders of one loaded scene, the same seed, the same bits."""
    fs = sources.prepare_file(sources.SceneSpec(str(_two_lights(tmp_path))), 16, mi.variant())
    sc = fs.load({"type": "independent", "sample_count": 4})
    with sources.render_threads():
        first = np.array(mi.render(sc, spp=4, seed=3))
        digests = {hashlib.sha1(np.array(mi.render(sc, spp=4, seed=3)).tobytes()).digest() for _ in range(60)}
    assert digests == {hashlib.sha1(first.tobytes()).digest()}



def test_eval_prepares_each_scene_file_once(mi_variant, monkeypatch, tmp_path):
    """A run checks, hashes and instantiates each scene file once, before any work (its steps used to
    prepare the files again each)."""
    from vcsampler.cli import main
    calls = []
    real = sources.prepare_file

    def spy(spec, *a, **kw):
        calls.append(spec.path)
        return real(spec, *a, **kw)
    monkeypatch.setattr(sources, "prepare_file", spy)
    out = tmp_path / "out"
    assert main(["eval", "-o", str(out), "--scene", str(_two_lights(tmp_path, integrator="direct")),
                 "--samplers", "independent", "--spp", "1", "--seeds", "1", "--size", "16", "--ref-spp", "16",
                 "--ref-batches", "2", "-j", "1", "--no-progress", "--no-battery", "--no-envlights",
                 "--no-denoise"]) == 0
    assert len(calls) == 1 and (out / "report.md").exists()

@pytest.mark.slow
def test_eval_on_a_scene_file_end_to_end(mi_variant, tmp_path):
    """A scene file and a built-in scene in one run, with a user reference for the file; report and CSV."""
    from vcsampler.cli import main
    from vcsampler.io import write_rgb_exr
    scene = _two_lights(tmp_path, integrator="direct")
    out = tmp_path / "out"
    common = ["--samplers", "independent,vcsampler", "--spp", "1,4", "--seeds", "2", "--size", "16",
              "--ref-spp", "64", "--ref-batches", "2", "--no-progress", "--no-battery", "--no-envlights"]
    assert main(["eval", "-o", str(out), "--scene", str(scene), "--scene", "soft_shadow", *common]) == 0
    text = (out / "report.md").read_text()
    assert "## Scene `two_lights`" in text and "## Scene `soft_shadow`" in text and "two_lights (16x8 px)" in text
    assert (out / "convergence_two_lights.png").exists() and (out / "crops_two_lights.png").exists()
    rows = (out / "measurements.csv").read_text().splitlines()
    assert len(rows) == 1 + 2 * 2 * 2 * 2
    # the same scene with the rendered reference handed in as the user's: reused renders? no: new key
    ref = next((out / "cache" / "references").glob("two_lights_*multijitter64x2.exr"))
    img = references.read_exr(ref)[0]
    write_rgb_exr(tmp_path / "mine.exr", img)
    out2 = tmp_path / "out2"
    assert main(["eval", "-o", str(out2), "--cache", str(out / "cache"), "--scene", str(scene),
                 "--reference", str(tmp_path / "mine.exr"), *common]) == 0
    text2 = (out2 / "report.md").read_text()
    assert "user's file" in text2 and "unknown" in text2
    # same image as reference -> the same measures as with the rendered reference
    import csv
    a = {(r["sampler"], r["spp"], r["seed"]): r["mse"] for r in csv.DictReader(open(out / "measurements.csv"))
         if r["scene"] == "two_lights"}
    b = {(r["sampler"], r["spp"], r["seed"]): r["mse"] for r in csv.DictReader(open(out2 / "measurements.csv"))}
    assert a == b


# --------------------------------------------------------------------------------------------------
# scene files whose sensor has no <sampler> (the harness adds one): each run in a fresh process, so
# that a crash fails the test instead of killing pytest

NO_SAMPLER_FILM = '<film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="16"/></film>'
_NO_SAMPLER = """
import sys
from pathlib import Path
import numpy as np
import vcsampler, mitsuba as mi
vcsampler.variant()
from vcsampler.harness import entries, references, sources
for path in sys.argv[1:]:
    fs = sources.prepare_file(sources.SceneSpec(path), 16, mi.variant())
    twin = sources.prepare_file(sources.SceneSpec(str(Path(path).with_suffix(".with.xml"))), 16, mi.variant())
    ref, _ = references.render_batch(fs, "multijitter", 8, 2, 0, None)   # the reference's path
    w, h = fs.resolution
    assert ref.shape == (h, w, 3) and np.isfinite(ref).all(), ref.shape
    for entry, spp in (("independent", 2), ("vcsampler", 4), ("stratified", 4)):
        imgs = []
        for src in (fs, twin):
            sc = src.load(entries.sampler_dict(entry, spp))               # the renders' path
            s = sc.sensors()[0]
            assert s.sampler().sample_count() == spp and list(s.film().size()) == [w, h], (entry, s.film().size())
            with sources.render_threads():
                imgs.append(np.array(mi.render(sc, spp=spp, seed=1)))
        # the sampler the harness adds renders what the same sampler written into the file does
        assert imgs[0].tobytes() == imgs[1].tobytes(), (path, entry)
    print("ok", Path(path).name, len(sources._parse(path, ())[0].nodes), w, h, s.film().rfilter().class_name())
"""


def _no_sampler_scene(folder: Path, name: str, shapes: int, film: str = NO_SAMPLER_FILM) -> Path:
    """A scene file whose sensor has no sampler, with ``shapes`` shapes: 5 + ``shapes`` parsed nodes
    (so 3 and 11 fill the node vector to 8 and 16, where appending the sampler node reallocates it);
    beside it ``NAME.with.xml``, the same with ``<sampler type="independent"/>`` in the sensor."""
    kinds = ("rectangle", "sphere", "disk")
    body = "".join(f'<shape type="{kinds[i % 3]}"><transform name="to_world"><translate x="{i % 4 - 1.5}"/>'
                   '<scale value="0.5"/></transform></shape>' for i in range(shapes))
    sensor = ('<sensor type="perspective"><float name="fov" value="40"/><transform name="to_world">'
              '<lookat origin="0,0,3" target="0,0,0" up="0,1,0"/></transform>{}' + film + '</sensor>')
    for suffix, sampler in ((".xml", ""), (".with.xml", '<sampler type="independent"/>')):
        (folder / f"{name}{suffix}").write_text(_xml('<integrator type="direct"/>' + sensor.format(sampler) + body +
                                                     '<emitter type="constant"/>'))
    return folder / f"{name}.xml"


def test_scene_files_without_a_sampler_load_and_render(mi_variant, tmp_path):
    """The sensor's sampler node is added by the harness: 5 to 16 nodes (two of them fill the node
    vector, so the append reallocates it: a segfault before), a film without width and height, one
    with an ``rfilter`` -- loaded and rendered like the same file with the sampler written in."""
    files = [_no_sampler_scene(tmp_path, f"shapes{k}", k) for k in (0, 1, 3, 11)]
    files.append(_no_sampler_scene(tmp_path, "default_film", 3, film='<film type="hdrfilm"/>'))
    files.append(_no_sampler_scene(tmp_path, "box_filter", 3, film=NO_SAMPLER_FILM.replace(
        "</film>", '<rfilter type="box"/></film>')))
    res = subprocess.run([sys.executable, "-c", _NO_SAMPLER, *map(str, files)], capture_output=True, text=True,
                         timeout=300, cwd=tmp_path)
    assert res.returncode == 0, (res.returncode, res.stderr[-3000:])
    got = [ln.split()[1:] for ln in res.stdout.splitlines() if ln.startswith("ok ")]
    assert [g[0] for g in got] == [f.name for f in files]
    assert {int(g[1]) for g in got} >= {8, 16}  # the counts that reallocate on an append
    assert [g[2:] for g in got[-2:]] == [["16", "12", "GaussianFilter"], ["16", "8", "BoxFilter"]]  # 768x576


def test_eval_on_a_scene_file_without_a_sampler(mi_variant, tmp_path):
    """``vcsampler eval --quick --scene`` on a file without a <sampler>, in a fresh process: a report."""
    scene = _no_sampler_scene(tmp_path, "bare", 3)
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "vcsampler", "eval", "--quick", "--scene", str(scene), "--size", "16", "8",
           "--samplers", "independent,vcsampler", "--spp", "1", "--seeds", "1", "--ref-spp", "16",
           "--ref-batches", "2", "-j", "1", "--no-progress", "--no-battery", "--no-denoise", "-o", str(out)]
    res = subprocess.run(cmd, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert res.returncode == 0, (res.returncode, res.stderr[-3000:])
    assert "## Scene `bare`" in (out / "report.md").read_text()
    assert len((out / "measurements.csv").read_text().splitlines()) == 1 + 2


def test_eval_on_a_window_without_error_and_other_refusals(mi_variant, tmp_path, capsys):
    """A crop that sees only a constant sky renders without error for every sampler: the report is
    written (ratios n/a, no ZeroDivisionError); a -D key given twice (Mitsuba takes the last, the cache
    key did not see the order) and --crop with a built-in scene are one-line errors."""
    from vcsampler.cli import main
    scene = tmp_path / "sky.xml"
    scene.write_text('<scene version="3.0.0"><integrator type="path"/><default name="d" value="3"/>'
                     '<sensor type="perspective"><float name="fov" value="30"/>'
                     '<transform name="to_world"><lookat origin="0,0,5" target="0,0,0" up="0,1,0"/></transform>'
                     '<film type="hdrfilm"><integer name="width" value="32"/><integer name="height" value="32"/>'
                     '<rfilter type="box"/></film></sensor>'
                     '<shape type="sphere"><float name="radius" value="0.$d"/><bsdf type="diffuse"/></shape>'
                     '<emitter type="constant"/></scene>')
    common = ["--samplers", "independent,vcsampler,zsobol", "--spp", "1,4", "--seeds", "2", "--size", "32",
              "--ref-spp", "64", "--ref-batches", "2", "-j", "1", "--no-progress", "--no-battery", "--no-envlights",
              "--no-denoise"]
    out = tmp_path / "out"
    assert main(["eval", "-o", str(out), "--scene", str(scene), "--crop", "0", "0", "8", "8", *common]) == 0
    text = (out / "report.md").read_text()
    assert "n/a (no error measured)" in text and "None" not in text
    assert main(["eval", "-o", str(tmp_path / "o2"), "--scene", str(scene), "-D", "d=2", "-D", "d=3", *common]) == 2
    assert "-D d is given more than once" in capsys.readouterr().err
    assert main(["eval", "-o", str(tmp_path / "o3"), "--scene", str(scene), "--scene", "cornell", "--crop", "0", "0",
                 "8", "8", *common]) == 2
    assert "--crop applies to --scene files, not to the built-in scenes (cornell)" in capsys.readouterr().err
    assert not (tmp_path / "o2").exists() and not (tmp_path / "o3").exists()


def test_spectrum_files_resolve_against_the_scene_and_key_the_cache(mi, tmp_path, monkeypatch):
    """A <spectrum filename="..."> is read by Mitsuba's parser itself: it resolves against the scene
    file's folder whatever the working directory, and its contents are part of the scene's key."""
    (tmp_path / "scene").mkdir()
    spd = tmp_path / "scene" / "refl.spd"
    spd.write_text("400 0.5\n500 0.6\n600 0.7\n700 0.8\n")
    path = tmp_path / "scene" / "s.xml"
    path.write_text('<scene version="3.0.0"><integrator type="path"/><sensor type="perspective">'
                    '<film type="hdrfilm"><integer name="width" value="8"/><integer name="height" value="8"/>'
                    '</film></sensor><shape type="sphere"><bsdf type="diffuse">'
                    '<spectrum name="reflectance" filename="refl.spd"/></bsdf></shape><emitter type="constant"/>'
                    '</scene>')
    monkeypatch.chdir(tmp_path)  # not the scene's folder
    previous = mi.variant()
    try:
        mi.set_variant("scalar_spectral")
        first = sources.prepare_file(sources.SceneSpec(str(path)), 8, mi.variant())
        assert str(spd.resolve()) in first.files
        spd.write_text("400 0.2\n500 0.3\n600 0.4\n700 0.5\n")
        assert sources.prepare_file(sources.SceneSpec(str(path)), 8, mi.variant()).key != first.key
    finally:
        mi.set_variant(previous)


def test_spectrum_files_of_includes_and_defaults_key_the_cache(mi, tmp_path, monkeypatch):
    """The spectrum file the parser reads is the one hashed: a name in an included file resolves against
    the scene's folder (as Mitsuba's parser does), and a $parameter takes its <default> value."""
    (tmp_path / "sub").mkdir()
    for name in ("a.spd", "b.spd", "sub/a.spd"):
        (tmp_path / name).write_text("400 0.5\n700 0.8\n")
    (tmp_path / "sub" / "inc.xml").write_text('<scene version="3.0.0"><bsdf type="diffuse" id="m">'
                                             '<spectrum name="reflectance" filename="a.spd"/></bsdf></scene>')
    path = tmp_path / "s.xml"
    path.write_text('<scene version="3.0.0"><default name="f" value="b.spd"/><integrator type="path"/>'
                    '<include filename="sub/inc.xml"/><sensor type="perspective"><film type="hdrfilm">'
                    '<integer name="width" value="8"/><integer name="height" value="8"/></film></sensor>'
                    '<shape type="sphere"><ref id="m"/></shape><shape type="sphere"><point name="center" x="2" '
                    'y="0" z="0"/><bsdf type="diffuse"><spectrum name="reflectance" filename="$f"/></bsdf>'
                    '</shape><emitter type="constant"/></scene>')
    monkeypatch.chdir(tmp_path / "sub")
    previous = mi.variant()
    try:
        mi.set_variant("scalar_spectral")
        fs = sources.prepare_file(sources.SceneSpec(str(path)), 8, mi.variant())
        assert {str((tmp_path / n).resolve()) for n in ("a.spd", "b.spd")} <= set(fs.files)
        assert str((tmp_path / "sub" / "a.spd").resolve()) not in fs.files
    finally:
        mi.set_variant(previous)
