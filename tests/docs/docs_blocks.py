"""The fenced code blocks of the documentation, and the ``warpsonar`` commands they show.

Read by tests/docs/test_docs_commands.py, whose docstring states the rules. A block's markers
are the HTML comments on the lines just above its opening fence (blank lines between them are
allowed), e.g. ``<!-- exit: 2 -->`` or ``<!-- fragment: examples/scenes/NAME.toml -->``.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
PAGES = (ROOT / "README.md", *sorted((ROOT / "docs").rglob("*.md")))
SHELL = ("bash", "sh", "shell", "console")

QUICK = ("run", "sidescan", "stability")      # the subcommands that simulate and accept --quick
MAX_LINES = 8                                 # a sidescan of more lines runs this many
GLOBAL_OPTIONS = ("-v", "-vv", "-vvv", "--verbose")

_FENCE = re.compile(r"^(\s*)(`{3,}|~{3,})\s*([\w+-]*)\s*$")
_MARKER = re.compile(r"^\s*<!--\s*([a-z]+)\s*(?::\s*(.*?))?\s*-->\s*$")
_NUMBER = re.compile(r"\d+(?:\.\d*)?(?:[eE][-+]?\d+)?")


def _relative(path: Path) -> str:
    return str(path.relative_to(ROOT)) if path.is_relative_to(ROOT) else path.name


@dataclass(frozen=True)
class Block:
    """One fenced block: its page, the line of its opening fence, language, text, markers."""

    page: Path
    line: int
    lang: str
    text: str
    markers: tuple[tuple[str, str], ...] = ()

    @property
    def where(self) -> str:
        return f"{_relative(self.page)}:{self.line}"

    def marker(self, name: str, default=None):
        return dict(self.markers).get(name, default)


def blocks(page: Path) -> list[Block]:
    """Every fenced block of a Markdown page, in page order."""
    lines = page.read_text(encoding="utf-8").splitlines()
    out, i = [], 0
    while i < len(lines):
        m = _FENCE.match(lines[i])
        if not m:
            i += 1
            continue
        indent, fence, lang = m.groups()
        start, body = i, []
        i += 1
        while i < len(lines) and not (lines[i].strip().startswith(fence[0] * len(fence))
                                      and not lines[i].strip().strip(fence[0])):
            body.append(lines[i][len(indent):] if lines[i].startswith(indent) else lines[i].lstrip())
            i += 1
        i += 1
        markers, j = [], start - 1
        while j >= 0 and (not lines[j].strip() or _MARKER.match(lines[j])):
            if lines[j].strip():
                name, value = _MARKER.match(lines[j]).groups()
                markers.append((name, value or ""))
            j -= 1
        out.append(Block(page, start + 1, lang.lower(), "\n".join(body) + "\n", tuple(reversed(markers))))
    return out


def all_blocks(langs: tuple[str, ...] | None = None) -> list[Block]:
    return [b for page in PAGES for b in blocks(page) if langs is None or b.lang in langs]


# --------------------------------------------------------------------------- shell lines

def _split(line: str) -> list[str]:
    """A shell line without its comment, split at ``&&``, ``||``, ``;`` and ``|`` outside quotes:
    segments and operators alternate."""
    parts, cur, quote, k = [], "", None, 0
    while k < len(line):
        ch = line[k]
        if quote:
            cur += ch
            if ch == quote:
                quote = None
        elif ch in "'\"":
            quote, cur = ch, cur + ch
        elif ch == "#" and (k == 0 or line[k - 1].isspace()):
            break
        elif line.startswith(("&&", "||"), k):
            parts += [cur.strip(), line[k:k + 2]]
            cur, k = "", k + 2
            continue
        elif ch in ";|":
            parts += [cur.strip(), ch]
            cur = ""
        else:
            cur += ch
        k += 1
    parts.append(cur.strip())
    return parts


def _is_warpsonar(segment: str) -> bool:
    return segment.split(maxsplit=1)[:1] == ["warpsonar"]


@dataclass(frozen=True)
class Command:
    """One shell line of a block that runs ``warpsonar``.

    ``shown`` is the line as the page shows it (continuations joined, the ``$`` prompt and the
    comment dropped), ``segments`` its segments and operators with the setup before the first
    ``warpsonar`` dropped, ``output`` the output a console block shows under it (None: none
    shown), ``exit`` the exit status the page implies.
    """

    block: Block
    line: int
    shown: str
    segments: tuple[str, ...]
    output: tuple[str, ...] | None
    exit: int

    @property
    def where(self) -> str:
        return f"{_relative(self.block.page)}:{self.line}"

    def shell(self, cuda: bool) -> tuple[str, tuple[str, ...]]:
        """The line the test runs, and what it changed in each ``warpsonar`` command."""
        parts, changes = [], []
        for k, seg in enumerate(self.segments):
            if k % 2 == 0 and _is_warpsonar(seg):
                tokens, changed = adapt(shlex.split(seg), cuda)
                parts.append(shlex.join(tokens))
                changes += changed
            else:
                parts.append(seg)
        return " ".join(parts), tuple(changes)


def subcommand(tokens: list[str]) -> int | None:
    for k, t in enumerate(tokens[1:], start=1):
        if t not in GLOBAL_OPTIONS:
            return k if not t.startswith("-") else None
    return None


def _value(tokens: list[str], option: str) -> tuple[int, str] | None:
    for k, t in enumerate(tokens):
        if t == option and k + 1 < len(tokens):
            return k + 1, tokens[k + 1]
        if t.startswith(option + "="):
            return k, t.split("=", 1)[1]
    return None


def adapt(tokens: list[str], cuda: bool) -> tuple[list[str], list[str]]:
    """A ``warpsonar`` command as the test runs it (the rules of the test module's docstring)."""
    tokens, changes = list(tokens), []
    for t in tokens:
        if t in ("<", ">", ">>", "2>", "&"):
            raise ValueError(f"redirection in a documented command is not supported: {shlex.join(tokens)}")
    k = subcommand(tokens)
    sub = tokens[k] if k is not None else None
    tiles = _value(tokens, "--tiles")
    if sub in QUICK and "--quick" not in tokens and not (sub == "run" and tiles and tiles[1] != "auto"):
        tokens.append("--quick")
        changes.append(f"{sub}: --quick appended")
    if sub == "sidescan":
        lines = _value(tokens, "--lines")
        if lines and lines[1].isdigit() and int(lines[1]) > MAX_LINES:
            j, n = lines
            tokens[j] = tokens[j].replace(n, str(MAX_LINES)) if "=" in tokens[j] else str(MAX_LINES)
            changes.append(f"sidescan: --lines {n} run as --lines {MAX_LINES}")
    if sub == "study" and _value(tokens, "--repeat") is None:
        tokens += ["--repeat", "1"]
        changes.append("study: --repeat 1 appended")
    device = _value(tokens, "--device")
    if device and device[1].startswith("cuda") and not cuda:
        j, name = device
        tokens[j] = tokens[j].replace(name, "cpu") if "=" in tokens[j] else "cpu"
        changes.append(f"--device {name} run as --device cpu (no CUDA device here)")
    return tokens, changes


def commands(block: Block) -> list[Command]:
    """The ``warpsonar`` command lines of a shell or console block, in block order."""
    if block.lang not in SHELL:
        return []
    exit_code = int(block.marker("exit", 0))
    raw = block.text.splitlines()
    logical: list[tuple[int, str, list[str]]] = []       # (line, text, output lines)
    k = 0
    while k < len(raw):
        line, first = raw[k], k
        console = block.lang == "console"
        if console and not line.startswith("$ "):
            if logical:
                logical[-1][2].append(line)
            k += 1
            continue
        if console:
            line = line[2:]
        while line.rstrip().endswith("\\") and k + 1 < len(raw):
            k += 1
            line = line.rstrip()[:-1] + " " + raw[k].strip()
        if not console and line.startswith("$ "):
            line = line[2:]
        logical.append((block.line + 1 + first, line, []))
        k += 1
    out = []
    for number, line, shown_output in logical:
        parts = _split(line)
        first = next((i for i in range(0, len(parts), 2) if _is_warpsonar(parts[i])), None)
        if first is None:
            continue
        if first and all(op == "&&" for op in parts[1:first:2]):
            parts = parts[first:]                  # the setup before it (venv, pip install): CI's job
        while shown_output and not shown_output[-1].strip():
            shown_output.pop()
        output = tuple(shown_output) if block.lang == "console" and shown_output else None
        out.append(Command(block, number, " ".join(p for p in _split(line) if p), tuple(p for p in parts if p),
                           output, exit_code))
    return out


def all_commands() -> list[Command]:
    return [c for b in all_blocks(SHELL) for c in commands(b)]


def masked(lines) -> list[str]:
    """Output lines with every number replaced by ``#`` (times, rates and dates vary)."""
    out = [_NUMBER.sub("#", line.rstrip()) for line in lines]
    while out and not out[-1]:
        out.pop()
    return out


# --------------------------------------------------------------------------- TOML

_HEADER = re.compile(r"^\s*\[\[?\s*([A-Za-z0-9_-]+)[^\]]*\]\]?")


def toml_tables(text: str) -> list[tuple[str, str]]:
    """TOML text cut at its table headers: (top-level name, text) pairs; "" for what precedes
    the first header."""
    chunks, name, cur = [], "", []
    for line in text.splitlines(keepends=True):
        m = _HEADER.match(line)
        if m:
            chunks.append((name, "".join(cur)))
            name, cur = m.group(1), []
        cur.append(line)
    chunks.append((name, "".join(cur)))
    return [c for c in chunks if c[1].strip()]


def merge(base: str, fragment: str, names) -> str:
    """``base`` with its tables of the top-level ``names`` replaced by ``fragment``."""
    kept = [text for name, text in toml_tables(base) if name not in set(names)]
    return "".join(t if t.endswith("\n") else t + "\n" for t in kept) + "\n" + fragment
