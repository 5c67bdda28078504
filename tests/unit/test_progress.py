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
