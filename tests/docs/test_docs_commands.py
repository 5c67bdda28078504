"""Every command and scene the documentation shows runs, or parses, as the page says it does
(README.md and docs/**/*.md; the blocks are read by tests/docs/docs_blocks.py).

Commands. In a ```bash, ```sh, ```shell or ```console block, every line that runs
``warpsonar`` is a command (a ``\\`` continuation joined, a ``$`` prompt and a ``#`` comment
dropped; in a console block only the ``$`` lines are commands and the lines under one are
its output). A line's setup before its first ``warpsonar`` joined to it by ``&&`` (creating a
venv, ``pip install``: CI's job) is not run; the rest of the line runs under ``bash`` as
written (``&&``, ``||``, ``echo``). The commands of one page run in page order in one
temporary folder that holds copies of the repository's ``examples/`` and ``tiles/`` (relative
paths in the docs are relative to the repository root), so a command may read what an earlier
one of its page wrote; a command chosen alone first runs those before it. ``warpsonar`` is
this interpreter running this checkout's ``warpsonar.cli``. Each command must

* exit with status 0, or N where the block is marked ``<!-- exit: N -->`` (an HTML comment
  on the lines just above the fence: not rendered) as an example of an error;
* print no Python traceback;
* in a console block, print what the page shows under it, every number masked (times, rates,
  dates and sizes vary with the machine and the changes below): its stdout, or its stderr if
  it prints nothing on stdout (a refused command). Nothing shown: not compared.

So that the module stays within minutes on two cores, the test changes a command by these
rules only, and says so in a failure's message:

* ``run``, ``sidescan`` and ``stability`` get ``--quick`` when the line lacks it, except a
  ``run`` on a layout file (``--tiles FILE``: the layout sets every tile's spacing, and
  ``--quick`` is refused), which runs as written;
* ``sidescan --lines N`` with N above 8 runs 8 lines;
* ``study`` without ``--repeat`` gets ``--repeat 1``;
* ``--device cuda...`` runs on ``cpu`` where Warp sees no CUDA device.

Every subcommand is run by at least one documented command. Other lines of shell blocks
(``python examples/NAME.py``: tests/examples runs the scripts; ``python -m pytest``;
``python benchmarks/...``) and ```python blocks are not run here.

Other blocks. A ``--option`` in a synopsis (a ```text line that starts with ``warpsonar``)
must be one of its subcommand's, and the synopses of README.md and docs/cli.md must name
every subcommand. A ```toml block is a tile layout when it holds ``[[tile]]`` tables only:
it parses with ``parse_layout``, and when its first line names ``tiles/NAME.toml`` it is that
file's layout (its tiles equal), and when it names an ``examples/scenes/`` file, it fits that
scene (``resolve_layout``). A block with ``[domain]`` and ``[time]`` (all a scene needs;
``warpsonar/scene/reader.py``) is a whole scene: it parses with ``parse_scene`` (files
relative to the repository root). Any other block is a fragment: merged into a base scene,
whose tables of the names the fragment defines it replaces, it must parse; the base is the
built-in reference scene (``warpsonar/scenes/reference.toml``), or the scene file named by a
``<!-- fragment: examples/scenes/NAME.toml -->`` marker above the block (a fragment of that
scene, which need not fit the reference scene's domain). A scene that parses with a warning
(a seabed wholly below the domain: no effect) fails: it would show nothing. Every scene file
under ``examples/scenes/`` parses so too, those that an example script also writes
(sidescan_seabed, line_array, fractal_seabed) are that script's scene at its full size to the
files' rounding (tests/unit/test_layout.py resolves every layout under ``tiles/`` against its
scene).
"""

from __future__ import annotations

import logging
import math
import os
import re
import shlex
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest
from docs_blocks import ROOT, all_blocks, all_commands, blocks, commands, masked, merge

COMMANDS = all_commands()
TIMEOUT = 300                                    # s, one command


def _cuda() -> bool:
    from warpsonar.solver.device import init

    return bool(init().is_cuda_available())


@pytest.fixture(scope="module")
def shell_env(tmp_path_factory):
    """The environment the commands run in: ``warpsonar`` on PATH is this checkout's CLI."""
    bin_dir = tmp_path_factory.mktemp("bin")
    shim = bin_dir / "warpsonar"
    shim.write_text(f"#!/bin/sh\nexec {shlex.quote(sys.executable)} -c "
                    f"'import sys; from warpsonar.cli import main; sys.exit(main())' \"$@\"\n")
    shim.chmod(0o755)
    env = dict(os.environ)
    env["PATH"] = f"{bin_dir}{os.pathsep}{env.get('PATH', '')}"
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), *filter(None, [env.get("PYTHONPATH")])])
    env["MPLBACKEND"] = "Agg"
    return env, _cuda()


class PageRun:
    """The commands of one page, run in page order in one folder, each once."""

    def __init__(self, folder: Path, page_commands, env, cuda):
        self.folder, self.commands, self.env, self.cuda = folder, page_commands, env, cuda
        self.results: dict[int, tuple] = {}
        for name in ("examples", "tiles"):
            shutil.copytree(ROOT / name, folder / name,
                            ignore=shutil.ignore_patterns("output", "__pycache__", "*.h5", "*.png"))

    def run(self, k: int):
        for j in range(k + 1):
            if j not in self.results:
                line, changes = self.commands[j].shell(self.cuda)
                r = subprocess.run(["bash", "-c", line], cwd=self.folder, env=self.env, capture_output=True,
                                   text=True, timeout=TIMEOUT)
                self.results[j] = (line, changes, r)
        return self.results[k]

    def failed_before(self, k: int) -> list[str]:
        return [self.commands[j].where for j in range(k) if not _ok(self.commands[j], self.results[j][2])]


def _ok(cmd, r) -> bool:
    return r.returncode == cmd.exit and "Traceback (most recent call last)" not in r.stderr


@pytest.fixture(scope="module")
def pages(tmp_path_factory, shell_env):
    runs: dict[Path, PageRun] = {}

    def get(page: Path) -> PageRun:
        if page not in runs:
            folder = tmp_path_factory.mktemp(page.stem)
            runs[page] = PageRun(folder, [c for c in COMMANDS if c.block.page == page], *shell_env)
        return runs[page]

    return get


def _tail(text: str, n: int = 15) -> str:
    return "\n".join(text.rstrip().splitlines()[-n:])


@pytest.mark.parametrize("cmd", COMMANDS, ids=[f"{c.where} {' '.join(c.segments)[:60]}" for c in COMMANDS])
def test_documented_command_runs(cmd, pages):
    page = pages(cmd.block.page)
    k = page.commands.index(cmd)
    line, changes, r = page.run(k)
    context = (f"{cmd.where}: the page shows\n  {cmd.shown}\nrun as\n  {line}\n"
               f"(changes: {'; '.join(changes) or 'none'}) in {page.folder}\n"
               f"stdout:\n{_tail(r.stdout)}\nstderr:\n{_tail(r.stderr)}")
    earlier = page.failed_before(k)
    if earlier:
        context += f"\n(earlier commands of the page failed: {', '.join(earlier)})"
    assert "Traceback (most recent call last)" not in r.stderr, context
    status = r.returncode
    assert status == cmd.exit, f"exit status {status}, the page implies {cmd.exit}\n{context}"
    if cmd.output is not None:
        printed = r.stdout if r.stdout.strip() else r.stderr
        assert masked(printed.splitlines()) == masked(cmd.output), (
            "the output differs from the page's (numbers masked)\npage:\n" + "\n".join(cmd.output)
            + f"\nprinted:\n{printed}\n{context}")


def test_every_subcommand_is_run_by_some_documented_command():
    from docs_blocks import subcommand

    shown = set()
    for c in COMMANDS:
        for k in range(0, len(c.segments), 2):
            tokens = shlex.split(c.segments[k])
            j = subcommand(tokens) if tokens[:1] == ["warpsonar"] else None
            if j is not None:
                shown.add(tokens[j])
    assert shown == set(_subparsers()), f"subcommands no documented command runs: {set(_subparsers()) - shown}"


PAGE = """# A page

```bash
python3 -m venv .venv && . .venv/bin/activate && pip install '.[plot]' && warpsonar run -o a.h5 && warpsonar plot a.h5
warpsonar sidescan s.toml --lines 64 \\
    --device cuda:0 -o s.h5        # a comment
python examples/x.py --quick
T=1; warpsonar -v run s.toml --tiles tiles/t.toml || echo "failed: $?"
warpsonar study s.toml --tiles tiles/a.toml
```

<!-- exit: 2 -->

```console
$ warpsonar info missing.h5
warpsonar: error: 'missing.h5' does not exist
$ ls
a.h5
```

```text
warpsonar run [SCENE.toml]
```
"""


def test_the_collector_follows_the_rules(tmp_path):
    """The rules of this module's docstring, on a page that shows each of them."""
    page = tmp_path / "page.md"
    page.write_text(PAGE, encoding="utf-8")
    cmds = [c for b in blocks(page) for c in commands(b)]
    assert [c.line for c in cmds] == [4, 5, 8, 9, 15]
    runs = [c.shell(cuda=False) for c in cmds]
    assert runs[0] == ("warpsonar run -o a.h5 --quick && warpsonar plot a.h5", ("run: --quick appended",))
    assert runs[1][0] == "warpsonar sidescan s.toml --lines 8 --device cpu -o s.h5 --quick"
    assert cmds[1].shell(cuda=True)[0] == "warpsonar sidescan s.toml --lines 8 --device cuda:0 -o s.h5 --quick"
    assert runs[2] == ('T=1 ; warpsonar -v run s.toml --tiles tiles/t.toml || echo "failed: $?"', ())
    assert runs[3][0] == "warpsonar study s.toml --tiles tiles/a.toml --repeat 1"
    assert [c.exit for c in cmds] == [0, 0, 0, 0, 2]
    assert cmds[4].output == ("warpsonar: error: 'missing.h5' does not exist",) and cmds[0].output is None
    assert masked(["t = 1.5e-07 s, 12 steps"]) == masked(["t = 3 s, 1 steps"]) == ["t = # s, # steps"]


def test_the_docs_show_an_error_example_and_an_output():
    assert {c.exit for c in COMMANDS} >= {0, 2}, "no documented error example (<!-- exit: N -->)"
    assert any(c.output for c in COMMANDS), "no console block shows an output"


# --------------------------------------------------------------------------- synopses

def _subparsers() -> dict:
    import argparse

    from warpsonar.cli import _parser

    p = _parser()
    action = next(a for a in p._actions if isinstance(a, argparse._SubParsersAction))
    return dict(action.choices)


SYNOPSES = [b for b in all_blocks(("text",)) if any(l.startswith("warpsonar ") for l in b.text.splitlines())]
_OPTION = re.compile(r"(?<![\w-])(--?[A-Za-z][\w-]*)")


def _synopsis_lines(block) -> list[str]:
    """Its lines, a continuation (an indented line) joined to the line it continues."""
    out = []
    for line in block.text.splitlines():
        if line.startswith("warpsonar "):
            out.append(line.split("  #")[0])
        elif line.strip() and out and line[:1].isspace():
            out[-1] += " " + line.strip()
    return out


@pytest.mark.parametrize("block", SYNOPSES, ids=[b.where for b in SYNOPSES])
def test_synopsis_options_exist(block):
    from warpsonar.cli import _parser

    subs = _subparsers()
    for line in _synopsis_lines(block):
        sub = next((w for w in line.split()[1:] if w in subs), None)
        if sub is None:                                  # warpsonar [--version] ... {run, plan, ...}
            braces = re.search(r"\{([a-z, -]+)\}", line)
            assert braces, f"{block.where}: '{line}' names no subcommand of {sorted(subs)}"
            named = {w.strip() for w in braces.group(1).split(",")}
            assert named == set(subs), f"{block.where}: {{{braces.group(1)}}} is not the subcommands {sorted(subs)}"
            parser = _parser()
        else:
            parser = subs[sub]
        valid = set(parser._option_string_actions) | {"-vv"}
        for opt in _OPTION.findall(line):
            assert opt in valid, f"{block.where}: '{line}' shows {opt}, which {sub or 'warpsonar'} does not take"


@pytest.mark.parametrize("page", ["README.md", "docs/cli.md"])
def test_synopsis_names_every_subcommand(page):
    first = next(b for b in blocks(ROOT / page) if b in SYNOPSES)
    named = {line.split()[1] for line in _synopsis_lines(first) if not line.split()[1].startswith("[")}
    named |= {w.strip() for m in re.findall(r"\{([a-z, -]+)\}", first.text) for w in m.split(",")}
    assert set(_subparsers()) <= named, f"{first.where} leaves out {set(_subparsers()) - named}"


# --------------------------------------------------------------------------- TOML

TOML = all_blocks(("toml",))


def _kind(block) -> str:
    doc = tomllib.loads(block.text)
    if set(doc) == {"tile"}:
        return "layout"
    return "scene" if {"domain", "time"} <= set(doc) else "fragment"


@pytest.mark.parametrize("block", TOML, ids=[f"{b.where}" for b in TOML])
def test_documented_toml_parses(block, caplog):
    from warpsonar.coupling.layout import load_layout, parse_layout, resolve_layout
    from warpsonar.runner import builtin_scene_text
    from warpsonar.scene import load_scene, parse_scene

    kind = _kind(block)
    if kind == "layout":
        layout = parse_layout(block.text, name=block.where)
        first = block.text.lstrip().splitlines()[0]
        named = re.search(r"tiles/[\w.-]+\.toml", first)
        if named:
            assert layout.tiles == load_layout(ROOT / named.group(0)).tiles, (
                f"{block.where} shows {named.group(0)}, but its tiles differ from the file's")
        scene = re.search(r"examples/scenes/[\w.-]+\.toml", first)
        if scene:
            resolve_layout(layout, load_scene(ROOT / scene.group(0)))
    elif kind == "scene":
        assert block.marker("fragment") is None, f"{block.where} is a whole scene, but marked a fragment"
        parse_scene(block.text, base_dir=ROOT, name=block.where)
    else:
        base_path = block.marker("fragment")
        if base_path:
            base_dir = (ROOT / base_path).parent
            base = (ROOT / base_path).read_text(encoding="utf-8")
        else:
            base_dir, base = ROOT, builtin_scene_text("reference")
        text = merge(base, block.text, tomllib.loads(block.text))
        parse_scene(text, base_dir=base_dir, name=f"{block.where} merged into {base_path or 'the built-in scene'}")
    _no_warnings(caplog, block.where)


def _no_warnings(caplog, where):
    """A scene that parses with a warning (a seabed below the domain: no effect) is no example."""
    warned = [r.getMessage() for r in caplog.records if r.levelno >= logging.WARNING]
    assert not warned, f"{where} parses with warnings: {warned}"


SCENE_FILES = sorted((ROOT / "examples" / "scenes").glob("*.toml"))


@pytest.mark.parametrize("path", SCENE_FILES, ids=[p.name for p in SCENE_FILES])
def test_scene_file_parses(path, caplog):
    from warpsonar.scene import load_scene

    load_scene(path)
    _no_warnings(caplog, path.name)


def _close(a, b, where="") -> list[str]:
    """Where two parsed TOML documents differ (numbers within 1e-3, the scene files' rounding)."""
    if isinstance(a, dict) and isinstance(b, dict):
        if set(a) != set(b):
            return [f"{where}: keys {sorted(set(a) ^ set(b))}"]
        return [d for k in a for d in _close(a[k], b[k], f"{where}.{k}")]
    if isinstance(a, list) and isinstance(b, list):
        if len(a) != len(b):
            return [f"{where}: {len(a)} against {len(b)} entries"]
        return [d for i, (x, y) in enumerate(zip(a, b)) for d in _close(x, y, f"{where}[{i}]")]
    if isinstance(a, (int, float)) and isinstance(b, (int, float)) and not isinstance(a, bool):
        return [] if math.isclose(a, b, rel_tol=1e-3, abs_tol=1e-9) else [f"{where}: {a} against {b}"]
    return [] if a == b else [f"{where}: {a!r} against {b!r}"]


@pytest.mark.parametrize("name, script, args", [
    ("sidescan_seabed.toml", "sidescan_image", (10,)),
    ("line_array.toml", "beamformed_image", (32, 16)),
    ("fractal_seabed.toml", "fractal_seabed", (20, "fractal")),
])
def test_scene_file_is_its_example_scripts_scene(name, script, args):
    """The scene files the docs run for an example are that script's scene at its full size."""
    import importlib

    sys.path.insert(0, str(ROOT / "examples"))
    try:
        module = importlib.import_module(script)
    finally:
        sys.path.remove(str(ROOT / "examples"))
    ours = tomllib.loads((ROOT / "examples" / "scenes" / name).read_text(encoding="utf-8"))
    theirs = tomllib.loads(module.scene_toml(*args))
    ours.get("output", {}).pop("file", None)
    theirs.get("output", {}).pop("file", None)
    assert not _close(ours, theirs), f"examples/scenes/{name} is not {script}.scene_toml{args}: {_close(ours, theirs)}"
