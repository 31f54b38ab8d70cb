"""The documentation a new user reads first states what the code does: the install line of
README.md, the commands of host/README.md, the examples of host/SCENE.md and host/ANIM.md."""
from __future__ import annotations

import re
import shlex
from pathlib import Path
from typing import List, Set

REPO = Path(__file__).resolve().parents[2]


def _read(rel: str) -> str:
    return (REPO / rel).read_text(encoding="utf-8")


def _code_blocks(text: str, lang: str = "") -> List[str]:
    """The fenced blocks of a Markdown text whose info string is LANG."""
    return re.findall(r"^```" + re.escape(lang) + r"\n(.*?)^```", text, re.S | re.M)


def _apt_packages(script: str) -> Set[str]:
    """The packages an `apt-get install` line of a shell text names (options left out)."""
    joined = script.replace("\\\n", " ")
    found: Set[str] = set()
    for line in joined.splitlines():
        words = shlex.split(line, comments=True)
        if "apt-get" in words and "install" in words:
            rest = words[words.index("install") + 1:]
            found |= {w for w in rest if not w.startswith("-")}
    return found


def test_readme_installs_what_ci_installs() -> None:
    ci = _apt_packages(_read(".ci/run"))
    readme = set().union(*(_apt_packages(b) for b in _code_blocks(_read("README.md"), "sh")))
    assert ci, ".ci/run has no apt-get install line"
    assert readme == ci, (f"README.md's apt-get install line differs from .ci/run's: "
                          f"missing {sorted(ci - readme)}, extra {sorted(readme - ci)}")


def test_readme_starts_with_the_two_commands() -> None:
    first = _code_blocks(_read("README.md"), "sh")[0]
    assert [ln.split("#")[0].strip() for ln in first.strip().splitlines()] == ["make demo", "make test"]
