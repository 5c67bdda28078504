"""The progress bar: ETA and Mcells/s on a terminal, nothing elsewhere."""

import io

from warpsonar.solver.progress import ProgressBar


class Tty(io.StringIO):
    def isatty(self):
        return True


def test_bar_on_a_terminal_shows_eta_and_rate():
    out = Tty()
    bar = ProgressBar(total=100, cells=1_000_000, stream=out)
    bar.update(50, force=True)
    bar.close(100)
    text = out.getvalue()
    assert "50%" in text and "100%" in text and "ETA" in text and "Mcells/s" in text
    assert text.endswith("\n")


def test_no_bar_when_not_a_terminal_or_disabled():
    out = io.StringIO()
    bar = ProgressBar(total=10, cells=10, stream=out)
    bar.update(5, force=True)
    bar.close(10)
    assert out.getvalue() == ""
    tty = Tty()
    bar = ProgressBar(total=10, cells=10, stream=tty, enabled=False)
    bar.update(5, force=True)
    assert tty.getvalue() == ""


def test_a_slow_set_up_says_that_kernels_compile_on_a_terminal():
    """Only on a terminal, and only when the set-up outlasts the notice's delay."""
    import io
    import time

    from warpsonar.grid.tiles import single_tile
    from warpsonar.scene import parse_scene
    from warpsonar.solver.simulation import _compile_notice

    from conftest import scene_text

    tone = "{ type = \"tone-burst\", frequency = 75e3, cycles = 3 }"
    tiles = (single_tile(parse_scene(scene_text(sources=[(0.03, 0.05, tone)]))),)

    class Terminal(io.StringIO):
        def isatty(self):
            return True

    slow, quick, pipe = Terminal(), Terminal(), io.StringIO()
    with _compile_notice(tiles, "float32", stream=slow, after=0.05):
        time.sleep(0.3)
    with _compile_notice(tiles, "float32", stream=quick, after=0.5):
        pass
    with _compile_notice(tiles, "float32", stream=pipe, after=0.0):
        time.sleep(0.1)
    assert "compiling kernels for order 4, float32" in slow.getvalue() and "first run only" in slow.getvalue()
    time.sleep(0.6)
    assert quick.getvalue() == "" and pipe.getvalue() == ""
