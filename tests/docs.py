"""The pages of documentation (the README and docs/*.md) and the commands they show, for the tests.

A documented command is a line that starts with ``opener-cad `` inside a fenced code block or a
block indented by four spaces. A trailing ``# exit N`` states its exit code (0 otherwise), a
trailing ``# ...`` is a comment, and ``> file`` keeps its output in that file. A comment that says
``minutes`` marks a command too costly for the tests (a DEM run): the tests check that its command
and every option it names exist, and do not run it.
"""

from __future__ import annotations

import re
import shlex
from dataclasses import dataclass
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = ROOT / "README.md"
PAGES = [README] + sorted((ROOT / "docs").glob("*.md"))


def page_text(page: Path) -> str:
    return Path(page).read_text(encoding="utf-8")


def section(page: Path, title: str) -> str:
    """The text of the ``## <title>`` section of a page, up to the next ``## `` heading."""
    lines = page_text(page).splitlines()
    start = lines.index(f"## {title}")
    end = next((i for i in range(start + 1, len(lines)) if lines[i].startswith("## ")), len(lines))
    return "\n".join(lines[start:end]) + "\n"


def code_lines(text: str) -> list[str]:
    """Every line of the fenced and of the four-space-indented code blocks of ``text``, in order."""
    out, fenced = [], False
    for line in text.splitlines():
        if line.lstrip().startswith("```"):
            fenced = not fenced
            continue
        if fenced or line.startswith("    "):
            out.append(line.strip())
    return out


@dataclass(frozen=True)
class Command:
    line: str  # as written, without its comment
    args: tuple[str, ...]  # after "opener-cad"
    exit_code: int
    redirect: str | None
    costly: bool = False  # '# ... minutes': not run by the tests


_EXIT = re.compile(r"#\s*exit\s+(\d+)")


def commands(text: str) -> list[Command]:
    """The ``opener-cad`` commands of ``text``, in order."""
    out = []
    for line in code_lines(text):
        if not line.startswith("opener-cad "):
            continue
        code = _EXIT.search(line)
        command = line.split(" #")[0].strip()
        redirect = None
        if ">" in command:
            command, redirect = (part.strip() for part in command.split(">", 1))
        comment = line.split(" #", 1)[1] if " #" in line else ""
        out.append(Command(command, tuple(shlex.split(command)[1:]), int(code.group(1)) if code else 0, redirect,
                           "minutes" in comment))
    return out
