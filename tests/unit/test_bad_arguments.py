"""Every subcommand, fed a family of bad arguments, answers with one sentence on stderr and a
non-zero exit code: never a traceback."""

import h5py
import numpy as np
import pytest

from conftest import scene_text
from warpsonar import cli

TONE = '{ type = "tone-burst", frequency = 75e3, cycles = 3 }'


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    scene = d / "scene.toml"
    scene.write_text(scene_text(sources=[(0.03, 0.05, TONE)], grid="dx = 2e-3", duration=2e-5))
    (d / "folder").mkdir()
    (d / "empty.toml").write_text("")
    (d / "garbage.toml").write_text("this is = [not toml")
    (d / "binary.toml").write_bytes(b"\xff\xfe\x00bad")
    (d / "text.h5").write_text("not hdf5")
    with h5py.File(d / "other.h5", "w") as f:
        f["x"] = np.arange(3)
    good = d / "good.h5"
    assert cli.main(["run", str(scene), "-o", str(good), "--quiet"]) == 0
    (d / "truncated.h5").write_bytes(good.read_bytes()[:2000])
    (d / "layout.toml").write_text("[[tile]]\nx = [0.0, 0.1]\n")
    return d


def cases(d):
    s, f = str(d / "scene.toml"), str(d / "folder")
    missing = str(d / "missing.toml")
    bad_scenes = [missing, f, str(d / "empty.toml"), str(d / "garbage.toml"), str(d / "binary.toml")]
    bad_outputs = [str(d / n) for n in ("missing.h5", "text.h5", "other.h5", "truncated.h5")] + [f]
    out = str(d / "out.h5")
    yield from (["run", x] for x in bad_scenes)
    yield from (["run", s, *a] for a in (["--threads", "0"], ["--threads", "x"], ["--device", "tpu"],
                                         ["--tiles", missing], ["--tiles", str(d / "garbage.toml")],
                                         ["--tiles", str(d / "layout.toml")], ["-o", f], ["-o", s],
                                         ["--bogus"], ["--quick", "--tiles", str(d / "layout.toml")]))
    yield from (["plan", x] for x in bad_scenes)
    yield from (["plan", s, *a] for a in (["--tiles", missing], ["--device", "tpu"], ["--tiles", str(d / "layout.toml")]))
    yield from (["info", x] for x in bad_outputs)
    yield from (["rerun", x] for x in bad_outputs)
    yield ["rerun", str(d / "good.h5"), "--device", "tpu"]
    yield ["info"]
    yield from (["plot", x] for x in bad_outputs)
    yield from (["plot", str(d / "good.h5"), *a] for a in (["-o", str(d / "x.toml")], ["-o", f], ["--kind", "nope"],
                                                          ["--scale", "x"], ["--kind", "waterfall"]))
    yield ["sidescan", s]
    yield from (["sidescan", s, "--scheduler", "serial", *a] for a in (
        ["--lines", "0", "-o", out], ["--lines", "2", "-o", f], ["--lines", "2", "-o", s],
        ["--lines", "2", "-o", out, "--line-spacing", "-1"], ["--lines", "2", "-o", out, "--object-lines", "bad"],
        ["--lines", "2", "-o", out, "--receiver", "nope"], ["--lines", "2", "-o", out, "--png", str(d / "x.toml")],
        ["--lines", "x", "-o", out]))
    yield from (["sidescan", x, "--lines", "2", "-o", out] for x in bad_scenes)
    yield from (["study", x] for x in bad_scenes)
    yield from (["study", s, *a] for a in (["--tiles", missing], ["--threads", "0"], ["--reference", "nope"],
                                           ["--repeat", "0"], ["--csv", f], ["-o", s]))
    yield from (["stability", *a] for a in (["--case", "nope"], ["--device", "tpu"]))
    yield ["nonsense"]
    yield []


def test_no_subcommand_answers_bad_arguments_with_a_traceback(files, capsys):
    failures = []
    for argv in cases(files):
        try:
            code = cli.main(argv)
        except SystemExit as e:                     # argparse's own refusals
            code = e.code
        except Exception as e:                      # a traceback is what the test exists to catch
            failures.append(f"{argv}: {e.__class__.__name__}: {e}")
            continue
        err = capsys.readouterr().err.strip()
        if code in (0, None):
            failures.append(f"{argv}: exit code {code}")
        elif "Traceback" in err or not err:
            failures.append(f"{argv}: stderr {err!r}")
        elif not err.splitlines()[-1].startswith(("warpsonar: error:", "warpsonar: run failed")):
            failures.append(f"{argv}: last line {err.splitlines()[-1]!r}")
    assert not failures, "\n".join(failures)


def test_a_byte_order_mark_is_read_as_text(files, tmp_path):
    bom = tmp_path / "bom.toml"
    bom.write_bytes(b"\xef\xbb\xbf" + (files / "scene.toml").read_bytes())
    assert cli.main(["plan", str(bom), "--no-calibrate"]) == 0


def test_verbose_after_the_subcommand(files, capsys):
    assert cli.main(["plan", str(files / "scene.toml"), "--no-calibrate", "-v"]) == 0


def test_a_broken_pipe_ends_quietly(files, capsys, monkeypatch):
    import builtins

    real = builtins.print

    def closed(*a, **k):
        if k.get("file") is None:
            raise BrokenPipeError(32, "Broken pipe")
        return real(*a, **k)

    monkeypatch.setattr(builtins, "print", closed)
    monkeypatch.setattr(cli, "_redirect_stdout", lambda: None)
    assert cli.main(["info", str(files / "good.h5")]) == 141


def test_run_scene_takes_a_path(files, tmp_path):
    from warpsonar.runner import run_scene

    r = run_scene(files / "scene.toml", output=tmp_path / "p.h5", progress=False)
    assert r.summary.complete and (tmp_path / "p.h5").is_file()


def test_a_seabed_below_the_domain_is_warned_of(caplog):
    from warpsonar.scene import parse_scene

    text = scene_text(sources=[(0.03, 0.05, TONE)], grid="dx = 2e-3", duration=2e-5) + "\n[seabed]\ndepth = 0.2\n"
    with caplog.at_level("WARNING", logger="warpsonar"):
        parse_scene(text)
    assert any("wholly below the domain" in r.message for r in caplog.records)
