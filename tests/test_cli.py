"""The command line's one grammar (output, sampler spec, variant, jobs, help, mistyped options) and its
bad-input rule: one line ``vcsampler VERB: error: ...`` naming the parameter, exit status 2, checked
before any long work, nothing written."""
import argparse
import json
import re
import subprocess
import sys

import numpy as np
import pytest

from vcsampler.cli import COMMANDS, build_parser, main
from vcsampler.samplers.spec import format_sampler, parse_sampler, parse_samplers, sampler_dict

SCENE = """<scene version="3.0.0">{integrator}
  <sensor type="perspective">
    <transform name="to_world"><lookat origin="0,0,4" target="0,0,0" up="0,1,0"/></transform>
    <film type="hdrfilm"><integer name="width" value="16"/><integer name="height" value="12"/></film>
    <sampler type="{sampler}"><integer name="sample_count" value="{spp}"/></sampler>
  </sensor><shape type="sphere"/><emitter type="constant"/></scene>"""


def _scene(tmp_path, name="s.xml", integrator='<integrator type="path"/>', sampler="independent", spp=2):
    p = tmp_path / name
    p.write_text(SCENE.format(integrator=integrator, sampler=sampler, spp=spp))
    return p


def _error_line(capsys, verb: str) -> str:
    """The one line on stderr of a refused command (anything else fails the test)."""
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 1, err
    assert err[0].startswith(f"vcsampler {verb}: error: "), err[0]
    return err[0]


# ---- the sampler spec --------------------------------------------------------------------------------

def test_sampler_spec_grammar():
    assert parse_sampler("independent") == ("independent", {})
    assert parse_sampler("vcsampler:pattern=net,mask_size=64,sigma=1.9,x=true") == (
        "vcsampler", {"pattern": "net", "mask_size": 64, "sigma": 1.9, "x": True})
    assert parse_sampler('{"type": "stratified", "jitter": false}') == ("stratified", {"jitter": False})
    assert parse_sampler({"type": "zsobol", "seed": 3}) == ("zsobol", {"seed": 3})
    assert format_sampler("vcsampler", {"sigma": 1.5, "x": False, "pattern": "net"}) == \
        "vcsampler:sigma=1.5,x=false,pattern=net"
    for spec in ("vcsampler:pattern=net,mask_size=64", "independent", "zsobol:seed=3"):
        assert format_sampler(*parse_sampler(spec)) == spec
    assert sampler_dict("vcsampler:pattern=net", 16) == {"type": "vcsampler", "sample_count": 16, "pattern": "net"}
    assert parse_samplers("independent,vcsampler:pattern=net,mask_size=64,zsobol") == [
        "independent", "vcsampler:pattern=net,mask_size=64", "zsobol"]
    assert parse_samplers("vcsampler:sigma=1.9,vcsampler:mask_size=64") == ["vcsampler:sigma=1.9",
                                                                          "vcsampler:mask_size=64"]
    assert parse_samplers("independent  zsobol") == ["independent", "zsobol"]
    assert parse_samplers('[{"type": "vcsampler", "pattern": "net"}, {"type": "independent"}]') == [
        "vcsampler:pattern=net", "independent"]
    assert parse_samplers('{"type": "vcsampler", "mask_size": 64}') == ["vcsampler:mask_size=64"]
    for bad in ("", "9x", "vc:pattern", "vc:=3", "vc:sample_count=4", "{oops", '{"pattern": "net"}',
                '{"type": "vc", "mask": "a,b"}', '{"type": "vc", "x": [1]}', "[]"):
        with pytest.raises(ValueError, match="sampler"):
            parse_samplers(bad)


# ---- one grammar over the verbs --------------------------------------------------------------------------

def test_every_verb_has_output_and_the_rendering_verbs_variant_and_jobs():
    _, verbs = build_parser()
    assert set(verbs) == set(COMMANDS)
    for verb, p in verbs.items():
        options = {s for a in p._actions for s in a.option_strings}
        assert {"-o", "--output"} <= options, verb
        if verb in ("render", "eval", "check"):
            assert {"--variant", "-j", "--jobs"} <= options, verb
    assert {"-j", "--jobs"} <= {s for a in verbs["paper"]._actions for s in a.option_strings}


def test_help_says_each_default_once(capsys):
    """No option's help says its default twice (the formatter adds one only where the text has none)."""
    _, verbs = build_parser()
    for verb, p in verbs.items():
        formatter = p._get_formatter()
        for action in p._actions:
            if action.help in (None, argparse.SUPPRESS):
                continue
            text = formatter._expand_help(action) if action.help else ""
            assert text.lower().count("default") <= 1, (verb, action.option_strings, text)
            assert "(default: None)" not in text and "(default: False)" not in text
        p.format_help()
    render_help = verbs["render"].format_help()
    assert "render seed (default: 0)" in " ".join(render_help.split())  # a 0 default is said too


def test_mistyped_option_prints_the_verbs_usage(capsys):
    with pytest.raises(SystemExit) as exc:
        main(["render", "scene.xml", "--sampe", "4"])
    assert exc.value.code == 2
    err = capsys.readouterr().err
    assert "usage: vcsampler render" in err and "--sampe" in err and "did you mean --sampler" in err
    with pytest.raises(SystemExit):
        main(["eval", "-o", "x", "--smaplers", "independent"])
    assert "usage: vcsampler eval" in capsys.readouterr().err


def test_deprecated_spellings_still_work(capsys):
    parser, _ = build_parser()
    args = parser.parse_args(["eval", "--out", "somewhere"])
    assert args.output == "somewhere"
    assert "--out is deprecated" in capsys.readouterr().err
    args = parser.parse_args(["check", "--json", "r.json"])
    assert args.output == "r.json"


# ---- bad input: one line, exit 2, nothing written ---------------------------------------------------------

def test_render_refuses_bad_input_before_rendering(mi, tmp_path, capsys):
    ok = _scene(tmp_path)
    (tmp_path / "d.exr").mkdir()
    cases = [
        (["-o", str(tmp_path / "a.txt")], "-o/--output must end in"),
        (["-o", str(tmp_path / "d.exr")], "is a folder"),
        (["--spp", "-1"], "--spp"),
        (["--seed", "-1"], "--seed"),
        (["-j", "0"], "--jobs"),
        (["--sampler", "vcsampler:pattern"], "--sampler"),
        (["--sampler", "vcsampler:pattern=halton"], "property 'pattern' must be one of"),
        (["--sampler", "vcsampler:pattern=net", "--spp", "3"], "power-of-two sample_count"),
        (["--sampler", "nosuchsampler"], 'Plugin "nosuchsampler" not found'),
        (["--variant", "no_such_variant"], "no_such_variant"),
    ]
    for extra, needle in cases:
        out = tmp_path / "o.exr"
        assert main(["render", str(ok), "-o", str(out), *extra]) == 2, extra
        line = _error_line(capsys, "render")
        assert needle in line, (extra, line)
        assert not out.exists() and not list(tmp_path.glob(".o.exr*")), extra
    (tmp_path / "file").write_text("x")
    assert main(["render", str(ok), "-o", str(tmp_path / "file" / "o.exr")]) == 2
    assert "file' is not a folder" in _error_line(capsys, "render")
    assert main(["render", str(tmp_path / "missing.xml")]) == 2
    assert "does not exist" in _error_line(capsys, "render")


def test_render_refuses_bad_scenes(mi, tmp_path, capsys):
    no_integrator = _scene(tmp_path, "noint.xml", integrator="")
    assert main(["render", str(no_integrator), "-o", str(tmp_path / "o.exr")]) == 2
    assert "has no <integrator>" in _error_line(capsys, "render")
    zero = _scene(tmp_path, "zero.xml", sampler="vcsampler", spp=0)
    assert main(["render", str(zero), "-o", str(tmp_path / "o.exr")]) == 2
    assert "vcsampler: property 'sample_count' must be an integer in [1, 2**20], got 0" in _error_line(capsys, "render")
    net = _scene(tmp_path, "net.xml", sampler="vcsampler", spp=3).read_text().replace(
        '<integer name="sample_count"', '<string name="pattern" value="net"/><integer name="sample_count"')
    (tmp_path / "net.xml").write_text(net)
    assert main(["render", str(tmp_path / "net.xml"), "-o", str(tmp_path / "o.exr")]) == 2
    assert "power-of-two" in _error_line(capsys, "render")
    (tmp_path / "broken.xml").write_text("<scene version='3.0.0'><sensor")
    assert main(["render", str(tmp_path / "broken.xml"), "-o", str(tmp_path / "o.exr")]) == 2
    _error_line(capsys, "render")
    assert not (tmp_path / "o.exr").exists()


def test_render_options_and_same_bits_in_every_process(mi, tmp_path, capsys):
    """--sampler with options, -j, an 8-bit output; two processes give the same image (up to the last
    bits that Mitsuba's multi-threaded film accumulation can change: relative 1e-5)."""
    scene = _scene(tmp_path, sampler="independent", spp=2)
    png = tmp_path / "o.png"
    assert main(["render", str(scene), "--sampler", "vcsampler:pattern=net,mask_size=64", "--spp", "4",
                 "-j", "2", "-o", str(png)]) == 0
    assert "sampler vcsampler, 4 spp" in capsys.readouterr().out
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    outs = []
    for k in range(2):
        out = tmp_path / f"r{k}.exr"
        cmd = [sys.executable, "-m", "vcsampler", "render", str(scene), "--sampler", "vcsampler:mask_size=64",
               "--spp", "8", "--seed", "3", "-o", str(out)]
        subprocess.run(cmd, check=True, capture_output=True, timeout=300)
        outs.append(np.array(mi.Bitmap(str(out))))
    assert np.allclose(outs[0], outs[1], rtol=1e-5, atol=1e-7)
    img = np.array(mi.Bitmap(str(tmp_path / "r0.exr")))
    assert img.shape[:2] == (12, 16) and np.isfinite(img).all() and img.mean() > 0


def test_render_switches_the_sampler_of_any_scene_mitsuba_reads(mi, tmp_path, capsys):
    """--sampler goes through Mitsuba's own parser: comments with '--' (which strict XML refuses), a
    sensor from an <include>, a sampler shared by <ref>, enough shapes that appending the new sampler node
    reallocates the parser's node list; the scene's sample_count and seed are kept."""
    sensor = ('<sensor type="perspective"><transform name="to_world"><lookat origin="0,0,4" target="0,0,0" '
              'up="0,1,0"/></transform><film type="hdrfilm"><integer name="width" value="16"/>'
              '<integer name="height" value="12"/></film><ref id="shared"/></sensor>')
    (tmp_path / "sensor.xml").write_text(f'<scene version="3.0.0">{sensor}</scene>')
    (tmp_path / "s.xml").write_text(
        '<scene version="3.0.0"><!-- a comment -- with dashes --><integrator type="path"/>'
        '<sampler type="independent" id="shared"><integer name="sample_count" value="3"/>'
        '<integer name="seed" value="5"/></sampler>'
        '<include filename="sensor.xml"/><shape type="sphere"/><emitter type="constant"/>'
        + "".join(f'<shape type="sphere"><point name="center" x="{i}" y="0" z="-9"/></shape>' for i in range(40))
        + '</scene>')
    assert main(["render", str(tmp_path / "s.xml"), "--sampler", "vcsampler:mask_size=64", "-o",
                 str(tmp_path / "o.exr")]) == 0
    assert "sampler vcsampler, 3 spp" in capsys.readouterr().out
    img = np.array(mi.Bitmap(str(tmp_path / "o.exr")))
    assert img.shape[:2] == (12, 16) and np.isfinite(img).all() and img.mean() > 0


def test_render_one_thread_writes_openexr(tmp_path):
    """-j 1 with an .exr output finishes (Mitsuba's OpenEXR writer hangs with one Dr.Jit thread: the
    command restores the thread count before writing)."""
    scene = _scene(tmp_path, sampler="vcsampler", spp=2)
    out = tmp_path / "o.exr"
    cmd = [sys.executable, "-m", "vcsampler", "render", str(scene), "-j", "1", "-o", str(out)]
    subprocess.run(cmd, check=True, capture_output=True, timeout=120)
    assert out.stat().st_size > 0


def test_eval_leaves_out_a_default_entry_that_cannot_render_a_count():
    """Without --samplers, an entry that does not load at one of the counts asked for (the net at 3 spp) is
    left out and named (it aborted the run with a traceback in one line)."""
    from vcsampler.cli.evaluate import config_from_args
    parser, _ = build_parser()
    args = parser.parse_args(["eval", "-o", "unused", "--spp", "1,3,4", "--scenes", "cornell"])
    cfg = config_from_args(args)
    assert "vcsampler:pattern=net" not in cfg.samplers and "vcsampler" in cfg.samplers
    (why,) = [m for m in cfg.extra["missing_samplers"] if m.startswith("vcsampler:pattern=net")]
    assert "at 3 spp: vcsampler: pattern 'net' needs a power-of-two sample_count" in why


def test_render_with_aovs(mi, tmp_path, capsys):
    """An integrator with AOVs: an 8-bit or other non-EXR output is refused before rendering; an EXR file
    keeps the channels with their names (the film's bitmap, not numbered channels)."""
    scene = _scene(tmp_path, integrator='<integrator type="aov"><string name="aovs" value="dd:depth,nn:sh_normal"/>'
                                        '</integrator>')
    out = tmp_path / "a.png"
    assert main(["render", str(scene), "-o", str(out)]) == 2
    assert "writes 4 AOV channels (dd.T, nn.X, nn.Y, nn.Z), which only an .exr file keeps" in \
        _error_line(capsys, "render")
    assert not out.exists()
    exr = tmp_path / "a.exr"
    assert main(["render", str(scene), "-o", str(exr)]) == 0
    names = [f.name for f in mi.Bitmap(str(exr)).struct_()]
    assert {"dd.T", "nn.X", "nn.Y", "nn.Z"} <= set(names), names


def test_sample_counts_are_bounded(mi, vs):
    """The screen-space samplers' per-count tables grow with the count: counts above 2**20 are refused
    with one line before any table is made (2**31 - 1 asked for 16 GiB), the net's power of two first."""
    for name, opts, spp, needle in (("vcsampler", {}, 2 ** 20 + 1, "in [1, 2**20]"),
                                    ("vcsampler", {"pattern": "net"}, 2 ** 20 - 1, "power-of-two"),
                                    ("zsobol", {}, 2 ** 31 - 1, "in [1, 2**20]")):
        with pytest.raises(Exception, match=re.escape(needle)):
            mi.load_dict({"type": name, "sample_count": spp, **opts})
    s = mi.load_dict({"type": "vcsampler", "sample_count": 4})
    with pytest.raises(ValueError, match=re.escape("sample_count must be an integer in [1, 2**20]")):
        s.set_sample_count(2 ** 31 - 1)
    assert s.sample_count() == 4


def test_eval_and_check_refuse_unknown_patterns_before_any_work(mi, tmp_path, capsys):
    out = tmp_path / "ev"
    assert main(["eval", "-o", str(out), "--samplers", "vcsampler:pattern=halton", "--quick"]) == 2
    assert "--samplers" in (line := _error_line(capsys, "eval")) and "'pattern' must be one of" in line
    assert main(["eval", "-o", str(out), "--samplers", "vcsampler:pattern=net", "--spp", "3"]) == 2
    line = _error_line(capsys, "eval")
    assert "power-of-two" in line and "at 3 spp" in line and "Traceback" not in line
    assert main(["eval", "-o", str(out), "--samplers", "independent", "--ref-sampler", "vcsampler:pattern=net",
                 "--ref-spp", "24"]) == 2
    assert "at 6 spp" in (line := _error_line(capsys, "eval")) and "one batch of --ref-spp 24" in line
    for spp, needle in (("-4", "spp must be integers in [1, 65536]"), ("4,4", "spp must not repeat a count")):
        assert main(["eval", "-o", str(out), "--samplers", "independent", "--spp", spp]) == 2
        assert needle in _error_line(capsys, "eval"), spp
    aov = _scene(tmp_path, "aov.xml", integrator='<integrator type="aov"><string name="aovs" value="dd:depth"/>'
                                                 '</integrator>')
    assert main(["eval", "-o", str(out), "--scene", str(aov), "--samplers", "independent", "--quick"]) == 2
    assert "its integrator 'aov' writes channels other than radiance" in _error_line(capsys, "eval")
    assert main(["eval", "--samplers", "independent"]) == 2
    assert "-o/--output" in _error_line(capsys, "eval")
    (tmp_path / "taken").write_text("")
    assert main(["eval", "-o", str(tmp_path / "taken"), "--samplers", "independent"]) == 2
    assert "is a file, not a folder" in _error_line(capsys, "eval")
    assert not out.exists()
    assert main(["check", "--sampler", "independent,vcsampler:pattern=halton", "--seeds", "2"]) == 2
    line = _error_line(capsys, "check")
    assert "--sampler" in line and "'pattern' must be one of" in line
    assert main(["check", "--sampler", "independent", "-o", str(tmp_path / "r.txt")]) == 2
    assert "-o/--output must end in .json" in _error_line(capsys, "check")
    before = mi.variant()
    try:  # --variant switches the process's variant: switch back for the tests after this one
        assert main(["check", "--sampler", "independent", "--variant", "scalar_rgb", "--seeds", "2"]) == 2
        assert "needs an llvm_* or cuda_* variant" in _error_line(capsys, "check")
    finally:
        mi.set_variant(before)


def test_envlights_checks_every_output_before_writing(tmp_path, capsys):
    out = tmp_path / "lights.xml"
    assert main(["envlights", "sky", "--count", "8", "-o", str(out), "--png", str(tmp_path / "x.jpg")]) == 2
    assert "--png must end in .png" in _error_line(capsys, "envlights")
    assert not out.exists() and not list(tmp_path.iterdir())
    assert main(["envlights", "sky", "--count", "8", "-o", str(tmp_path / "l.txt")]) == 2
    assert "-o/--output must end in .xml or .json" in _error_line(capsys, "envlights")


def test_unwritable_output_names_the_file_not_a_temporary_one(tmp_path, capsys):
    """A write that fails (here: the output path is taken by a folder at write time) names the file the
    user asked for and leaves no temporary file."""
    from vcsampler.io import write_text
    target = tmp_path / "out.json"
    target.mkdir()
    with pytest.raises(OSError) as exc:
        write_text(target, "{}")
    assert exc.value.filename == str(target) and ".tmp" not in str(exc.value)
    assert sorted(p.name for p in tmp_path.iterdir()) == ["out.json"]
    (tmp_path / "blocker").write_text("")
    with pytest.raises(OSError) as exc:
        write_text(tmp_path / "blocker" / "x.json", "{}")
    assert exc.value.filename == str(tmp_path / "blocker" / "x.json")
    assert main(["mask", "--size", "8", "-o", str(tmp_path / "blocker" / "m.npy")]) == 2
    assert "blocker' is not a folder" in _error_line(capsys, "mask")
    assert main(["paper", "-o", str(tmp_path / "blocker"), "--quick"]) == 2
    assert "is a file, not a folder" in _error_line(capsys, "paper")


def test_check_writes_json_with_output(jit_variant, tmp_path, capsys):
    out = tmp_path / "r.json"
    assert main(["check", "--sampler", '{"type": "independent"}', "--spp", "4", "--dims", "2", "--seeds", "4",
                 "-o", str(out)]) in (0, 1)
    assert json.loads(out.read_text())["sampler"] == "independent"


def test_an_interrupted_render_is_not_a_result(mi, tmp_path, capsys, monkeypatch):
    """Ctrl-C: Mitsuba winds a render down and returns the partial image with the integrator's
    ``should_stop()`` set; ``vcsampler.interrupt.render`` raises KeyboardInterrupt then (a scalar render
    cancelled from another thread, as Mitsuba's SIGINT handler does), and the command line exits with 130
    and writes nothing."""
    import threading

    from vcsampler import interrupt
    previous = mi.variant()
    try:
        mi.set_variant("scalar_rgb")
        d = mi.cornell_box()
        d["sensor"]["film"].update(width=32, height=32)
        scene = mi.load_dict(d)
        threading.Timer(0.5, scene.integrator().cancel).start()
        with pytest.raises(KeyboardInterrupt):
            interrupt.render(scene, spp=1 << 16)  # minutes if it ran to the end
        assert np.array(interrupt.render(scene, spp=1)).shape == (32, 32, 3)  # the next render resets the flag
    finally:
        mi.set_variant(previous)
    ok, out = _scene(tmp_path), tmp_path / "o.exr"

    def stopped(*args, **kwargs):
        raise KeyboardInterrupt
    monkeypatch.setattr(interrupt, "render", stopped)
    assert main(["render", str(ok), "-o", str(out)]) == 130
    assert "vcsampler render: interrupted" in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.glob(".o.exr*"))


def test_sigterm_is_cleaned_up_as_ctrl_c_is(mi, tmp_path, capsys, monkeypatch):
    """``kill`` (SIGTERM) during a render: the command line's handler raises interrupt.Terminated, the
    render's output is not written, the exit code is 143 with one line; the handler is the caller's
    again afterwards."""
    import os
    import signal

    from vcsampler import interrupt
    ok, out = _scene(tmp_path), tmp_path / "o.exr"

    def killed(*args, **kwargs):
        os.kill(os.getpid(), signal.SIGTERM)
        raise AssertionError("SIGTERM did not stop the render")
    monkeypatch.setattr(interrupt, "render", killed)
    before = signal.getsignal(signal.SIGTERM)
    assert main(["render", str(ok), "-o", str(out)]) == 143
    assert capsys.readouterr().err.strip().splitlines()[-1] == "vcsampler render: terminated"
    assert not out.exists() and not list(tmp_path.glob(".o.exr*"))
    assert signal.getsignal(signal.SIGTERM) is before


def test_render_takes_scene_parameters(mi, tmp_path, capsys):
    """-D KEY=VALUE sets a $KEY of the scene file, with and without --sampler; an unused one is refused."""
    p = tmp_path / "param.xml"
    p.write_text(SCENE.format(integrator='<integrator type="path"/>', sampler="independent", spp=2)
                 .replace('name="width" value="16"', 'name="width" value="$w"'))
    for extra in ([], ["--sampler", "vcsampler"]):
        out = tmp_path / "p.exr"
        assert main(["render", str(p), "-D", "w=20", "-o", str(out), *extra]) == 0, extra
        assert np.array(mi.Bitmap(str(out))).shape[:2] == (12, 20)
        assert main(["render", str(p), "-D", "w=20", "-D", "nope=1", "-o", str(out), *extra]) == 2
        assert "nope" in _error_line(capsys, "render")
    assert main(["render", str(p), "-D", "=3"]) == 2
    assert "-D must be key=value" in _error_line(capsys, "render")
    assert main(["render", str(p), "-D", "parallel=false"]) == 2
    assert "'parallel' is an option of Mitsuba's loader, not a $parameter" in _error_line(capsys, "render")


def test_a_wrapped_keyboard_interrupt_is_an_interrupt():
    """Python raises a Ctrl-C's KeyboardInterrupt where it next runs bytecode -- inside Dr.Jit's custom op
    of mi.render, which wraps it in a RuntimeError: interrupt.render looks through the causes."""
    from vcsampler import interrupt
    try:
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as ki:
            raise RuntimeError("drjit.custom(<_RenderOp>): error") from ki
    except RuntimeError as exc:
        wrapped = exc
    assert interrupt.interrupted(wrapped) and not interrupt.interrupted(RuntimeError("other"))


def test_a_ctrl_c_during_imports_is_an_interrupt(monkeypatch, capsys):
    """Ctrl-C while the command line imports its verbs (numba, Mitsuba: a second or more) exits with 130
    and one line, also where the import turns the KeyboardInterrupt into an ImportError (Dr.Jit's
    extension does)."""
    import vcsampler.cli as cli
    real = cli.importlib.import_module

    def stopped(name, package=None):
        if name == ".optimize":
            try:
                raise KeyboardInterrupt
            except KeyboardInterrupt as ki:
                raise ImportError("Encountered an error while initializing the extension.") from ki
        return real(name, package)
    monkeypatch.setattr(cli.importlib, "import_module", stopped)
    assert main(["eval", "--help"]) == 130
    assert capsys.readouterr().err.strip() == "vcsampler eval: interrupted"
    monkeypatch.setattr(cli.importlib, "import_module", real)
    monkeypatch.setattr(cli, "build_parser", lambda: (_ for _ in ()).throw(ImportError("no numba")))
    with pytest.raises(ImportError):  # an import error that is not an interrupt stays one
        main(["eval"])



def test_interrupt_render_unwraps_a_keyboard_interrupt_from_dr_jit(monkeypatch):
    """Ctrl-C inside mi.render comes out as Dr.Jit's RuntimeError caused by a KeyboardInterrupt:
    interrupt.render raises KeyboardInterrupt (the command line's exit 130), other errors pass through."""
    import mitsuba as mi

    from vcsampler import interrupt

    def wrapped(*a, **kw):
        try:
            raise KeyboardInterrupt
        except KeyboardInterrupt as ki:
            raise RuntimeError("drjit.custom(<_RenderOp>): error") from ki
    monkeypatch.setattr(mi, "render", wrapped)
    with pytest.raises(KeyboardInterrupt):
        interrupt.render(object(), spp=1)
    monkeypatch.setattr(mi, "render", lambda *a, **kw: (_ for _ in ()).throw(RuntimeError("other")))
    with pytest.raises(RuntimeError, match="other"):
        interrupt.render(object(), spp=1)
