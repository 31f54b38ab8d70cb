"""The documentation a new user reads first states what the code does: the install line of
README.md, the commands of host/README.md and sim/README.md, the examples of host/SCENE.md and
host/ANIM.md, the porting steps of firmware/boards/template, and the files the documents name."""
from __future__ import annotations

import re
import shlex
import subprocess
import sys
from pathlib import Path
from typing import Dict, List, Set

import pytest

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


def _cli_options() -> Dict[str, Set[str]]:
    """Each fixel command and the option strings its parser takes."""
    import argparse

    from fixel.cli import build_parser

    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    return {name: {s for act in p._actions for s in act.option_strings}
            for name, p in sub.choices.items()}


def _command_rows() -> List[str]:
    """The first cell of each row of host/README.md's Commands table."""
    text = _read("host/README.md").split("## Commands", 1)[1].split("\n### ", 1)[0]
    return [m.group(1) for m in re.finditer(r"^\| `(fixel [^`]*)` \|", text, re.M)]


def test_host_readme_lists_every_command_with_real_options() -> None:
    cli = _cli_options()
    rows = _command_rows()
    documented = {r.split()[1] for r in rows}
    assert documented == set(cli), (f"host/README.md Commands: missing {sorted(set(cli) - documented)}, "
                                    f"not commands {sorted(documented - set(cli))}")
    for r in rows:
        opts = set(re.findall(r"(?<![\w-])(--?[a-z][\w-]*)", r))
        unknown = opts - cli[r.split()[1]]
        assert not unknown, f"host/README.md: `{r}`: fixel {r.split()[1]} has no {sorted(unknown)}"


def test_readme_names_every_command() -> None:
    line = re.search(r"its CLI: (.*?)\(Fixel bootloader", _read("README.md"), re.S)
    assert line, "README.md: the host tool's command list is gone"
    named = set(re.findall(r"`([a-z0-9]+)`", line.group(1)))
    assert named == set(_cli_options()), f"README.md names {sorted(named)}"


def test_adding_a_command_example_does_not_replace_one() -> None:
    block = _read("host/README.md").split("## Adding a command", 1)[1]
    name = re.search(r'@command\("([^"]+)"', block)
    assert name and name.group(1) not in _cli_options(), \
        "the example registers an existing command's name: copied, it would replace that command"


def test_scene_md_error_examples_are_what_load_says(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Each message SCENE.md shows is, word for word, what fixel.scene.load raises."""
    import json

    import pytest

    from fixel import scene
    from fixel.errors import InputError

    shown = _code_blocks(_read("host/SCENE.md"))[0].strip().splitlines()
    tri = {"positions": [[0, 0, 0], [1, 0, 0], [0, 1, 0]], "indices": [[0, 1, 2]]}
    bad_tri = dict(tri, indices=[[0, 1, 3]])
    obj = "".join(f"v {i} 0 0\n" for i in range(17)) + "v nan 0 1\n" \
        + "".join(f"f {i} {i + 1} 18\n" for i in range(1, 17))
    (tmp_path / "teapot.obj").write_text(obj)
    cases = [
        {"meshes": {"t": tri}, "objects": [{"mesh": "t"}, {"mesh": "t", "rotate": [1, 2]}]},
        {"meshes": {"tri": bad_tri}, "objects": [{"mesh": "tri"}]},
        {"meshes": {"teapot": {"file": "teapot.obj"}}, "objects": [{"mesh": "teapot"}]},
    ]
    monkeypatch.chdir(tmp_path)
    said = []
    for doc in cases:
        Path("scene.json").write_text(json.dumps(doc))
        with pytest.raises(InputError) as e:
            scene.load("scene.json")
        said.append(str(e.value))
    assert said == shown


def test_anim_md_json_example_loads() -> None:
    import json

    from fixel import anim

    blocks = _code_blocks(_read("host/ANIM.md"), "json")
    assert blocks, "host/ANIM.md: the animation JSON example is gone"
    rig = anim.from_json(json.loads(blocks[0]), "arm.json")
    assert len(rig.skeleton.parents) == 2


def test_bench_readme_names_the_default_configuration(monkeypatch: pytest.MonkeyPatch) -> None:
    """The build directories tests/bench/README.md runs are those run_bench.py builds for
    fixel_config.h's defaults, and its key to the name says the same numbers."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("run_bench", REPO / "tests/bench/run_bench.py")
    assert spec and spec.loader
    rb = importlib.util.module_from_spec(spec)
    monkeypatch.setitem(sys.modules, "run_bench", rb)  # its dataclasses look their module up
    spec.loader.exec_module(rb)
    default = rb.cfg_name(rb.DEFAULT_KNOBS)
    for rel in ("tests/bench/README.md", "tests/bench/render_bench.c"):
        dirs = re.findall(r"build/bench/(?:host|arm/\w+)/([\w-]+)/", _read(rel))
        assert dirs and set(dirs) == {default}, f"{rel} runs {sorted(set(dirs))}, not {default}"
    short = {"FXL_SUBPIXEL_BITS": "sp", "FXL_DEPTH_BITS": "d", "FXL_TRIG_TABLE_BITS": "t",
             "FXL_RECIP_METHOD": "r"}
    for knob, v in rb.DEFAULT_KNOBS.items():
        assert f"`{short[knob]}{v}` = `{knob}={v}`" in _read("tests/bench/README.md"), knob


def test_host_readme_replay_command_renders_the_recorded_frame(tmp_path: Path) -> None:
    """The `fixel-sim play` command host/README.md gives for a `--record` stream, with the
    simulator's panel filled in, draws the frame `fixel render --sim` captured."""
    import numpy as np
    from PIL import Image

    from conftest import BUILD, require
    from fixel.cli import main

    sim = BUILD / "o2" / "fixel-sim"
    require(sim.exists(), f"{sim} not built (make build/o2/fixel-sim)")
    row = next(r for r in _read("host/README.md").splitlines() if r.startswith("| `fixel render "))
    play = re.search(r"`fixel-sim (play [^`]*)`", row)
    assert play, "host/README.md: the render row gives no fixel-sim play command"
    panel = {"S.fxs": str(tmp_path / "s.fxs"), "out.ppm": str(tmp_path / "play.ppm"),
             "W": "128", "H": "64", "F": "rgb565"}
    scene_file = str(REPO / "host/tests/data/scene_basic.json")
    assert main(["-q", "render", scene_file, "--sim", "-o", str(tmp_path / "r.png"),
                 "--record", panel["S.fxs"]]) == 0
    argv = [str(sim)] + [panel.get(w, w) for w in play.group(1).split()]
    subprocess.run(argv, check=True, timeout=60)
    want = np.asarray(Image.open(tmp_path / "r.png").convert("RGB"))
    got = np.asarray(Image.open(tmp_path / "play.ppm").convert("RGB"))
    assert got.shape == want.shape and (got == want).all()


def test_template_readme_names_what_a_port_changes() -> None:
    """Each macro of the template's board_cfg.h and each variable of its board.mk is a line a
    port changes: the porting steps name them all (BOARD_NAME was left out, so a copied port
    still reported itself as "template")."""
    base = "firmware/boards/template/"
    steps = _read(base + "README.md")
    macros = re.findall(r"^#define (BOARD_\w+)[ (]", _read(base + "board_cfg.h"), re.M)  # not the guard
    variables = [v.replace("_template", "_<board>")
                 for v in re.findall(r"^(FXL_\w+?)\s*[:+]?=", _read(base + "board.mk"), re.M)]
    assert macros and variables
    missing = [name for name in macros + variables
               if not re.search(r"(?<!\w)" + re.escape(name) + r"(?!\w)", steps)]
    assert not missing, f"{base}README.md: the porting steps do not name {missing}"


def _summary_last_line(logdir: Path, suites: Dict[str, str]) -> str:
    """The closing line tests/harness/summary.py prints for suites whose logs end in the
    given counts (each suite exited 0)."""
    for name, counts in suites.items():
        (logdir / f"{name}.log").write_text(f"=== suite {name}\n{counts}\n")
        (logdir / f"{name}.rc").write_text("0\n")
    out = subprocess.run([sys.executable, str(REPO / "tests/harness/summary.py"), str(logdir),
                          *suites], capture_output=True, text=True, timeout=60).stdout
    return out.strip().splitlines()[-1]


def _make_test_lines() -> Dict[str, str]:
    """Where a user reads what `make test` ends with: README.md's first commands and the
    Makefile's header, which `make help` (the default goal) prints."""
    first = _code_blocks(_read("README.md"), "sh")[0]
    makefile = [ln for ln in _read("Makefile").splitlines() if ln.startswith("#")]
    return {"README.md": next(ln for ln in first.splitlines() if ln.startswith("make test")),
            "Makefile (make help)": next(ln for ln in makefile if re.match(r"#\s+make test\s", ln))}


@pytest.mark.parametrize("where", ["README.md", "Makefile (make help)"])
def test_make_test_closing_line_is_what_summary_prints(tmp_path: Path, where: str) -> None:
    """The `make test` line quotes the summary's closing line, N for each number and [...]
    around a part that only some runs print; it matches what summary.py prints with and
    without skipped tests (the skipped count was left out, so a run with a skipped test ended
    otherwise than the line says)."""
    line = _make_test_lines()[where]
    quoted = re.search(r'ends with "([^"]+)"', line)
    assert quoted, f"{where}: `{line}` quotes no closing line"
    pattern = re.escape(quoted.group(1)).replace("N", r"\d+").replace(r"\[", "(?:").replace(r"\]", ")?")
    runs = {"all passed": {"unit": "12 passed, 0 failed"},
            "one skipped": {"unit": "12 passed, 0 failed", "host": "7 passed, 2 skipped in 0.5s"}}
    for what, suites in runs.items():
        run_dir = tmp_path / what.replace(" ", "_")
        run_dir.mkdir()
        last = _summary_last_line(run_dir, suites)
        assert re.fullmatch(pattern, last), \
            f'{where} says `make test` ends with "{quoted.group(1)}"; with {what} it ends "{last}"'



def test_bluepill_readme_flash_figure_is_the_build() -> None:
    """The Blue Pill README's "about N KB of the 64 KB flash" is its ELF's flash (text, exidx
    and data, as `make size` counts it) rounded to KiB (it said 31 with the build at 29.7)."""
    import importlib.util

    from conftest import BUILD, require, require_tool

    elf = BUILD / "arm/m3-os-typical/boards/bluepill-st7789.elf"
    require(elf.exists(), f"{elf} not built (make fw-boards)")
    size_tool = require_tool("arm-none-eabi-size")
    spec = importlib.util.spec_from_file_location("size_report", REPO / "tests/emu/size_report.py")
    assert spec and spec.loader
    sr = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(sr)
    secs = sr.section_sizes(size_tool, elf)
    flash = sum(secs.get(s, 0) for s in sr.FLASH_SECTIONS)
    said = re.search(r"about\s+(\d+) KB of the 64 KB flash", _read("firmware/boards/bluepill-st7789/README.md"))
    assert said, "firmware/boards/bluepill-st7789/README.md: the flash figure is gone"
    assert int(said.group(1)) == round(flash / 1024), \
        f"bluepill-st7789 README says about {said.group(1)} KB of flash; the build takes {flash} bytes"


def test_adding_a_command_example_runs_as_a_module_of_its_own(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """The example of host/README.md "Adding a command", saved as a new module and listed in
    COMMAND_MODULES, adds its command with its options (without its imports it stopped at
    NameError: argparse, then command and connect)."""
    import argparse

    import fixel.cli as cli

    block = _code_blocks(_read("host/README.md").split("## Adding a command", 1)[1], "python")[0]
    (tmp_path / "readme_ping_cmd.py").write_text(block)
    monkeypatch.syspath_prepend(str(tmp_path))
    monkeypatch.setattr(cli, "COMMANDS", dict(cli.COMMANDS))
    monkeypatch.setattr(cli, "COMMAND_MODULES", cli.COMMAND_MODULES + ["readme_ping_cmd"])
    try:
        parser = cli.build_parser()
    finally:
        sys.modules.pop("readme_ping_cmd", None)
    sub = next(a for a in parser._actions if isinstance(a, argparse._SubParsersAction))
    name = re.search(r'@command\("([^"]+)"', block)
    assert name and name.group(1) in sub.choices
    opts = {s for act in sub.choices[name.group(1)]._actions for s in act.option_strings}
    assert {"--count", "--port", "--timeout"} <= opts


def test_flash_help_names_every_way_the_readme_shows() -> None:
    """Each way of flashing host/README.md's Commands table gives by an option (`--dfu`,
    `--uf2`) is named by `fixel --help`'s line for flash and by `fixel flash --help` (both
    spoke of the bootloader and DFU alone, and said an image without --dfu went to --port)."""
    import argparse

    from fixel.cli import build_parser

    ways = {m.group(0) for r in _command_rows() if r.startswith("fixel flash")
            for m in re.finditer(r"--(?:dfu|uf2)\b", r)}
    assert ways == {"--dfu", "--uf2"}, f"host/README.md's flash rows give {sorted(ways)}"
    sub = next(a for a in build_parser()._actions if isinstance(a, argparse._SubParsersAction))
    summary = next(str(a.help) for a in sub._choices_actions if a.dest == "flash")
    description = " ".join(str(sub.choices["flash"].description).split())
    for way in sorted(ways):
        assert way in summary, f"fixel --help: flash: {summary!r} does not name {way}"
        assert way in description, f"fixel flash --help does not name {way}: {description!r}"


def test_sim_readme_commands_run(tmp_path: Path) -> None:
    """The commands sim/README.md shows run as shown with the tools the top README's install
    line gives: its first block, and each pipeline of `fixel-sim` into another program (its
    `-o -` example piped into ImageMagick's convert, which that line does not install)."""
    import gzip
    import os

    from conftest import BUILD, require

    sim_dir = BUILD / "o2"
    require((sim_dir / "fixel-sim").exists(), f"{sim_dir / 'fixel-sim'} not built (make build/o2/fixel-sim)")
    text = _read("sim/README.md")
    block = re.search(r"\n\n((?:    .*\n)+)", text)
    assert block, "sim/README.md: the first commands are gone"
    shown = [ln.strip() for ln in block.group(1).splitlines() if not ln.strip().startswith("make ")]
    pipes = re.findall(r"`(fixel-sim [^`|]+\|[^`]+)`", text)
    assert shown and pipes, "sim/README.md: no command or pipeline found"
    env = dict(os.environ, PATH=f"{sim_dir}{os.pathsep}{os.environ['PATH']}")
    for cmd in shown + pipes:
        cmd = cmd.replace("build/o2/", f"{sim_dir}/")
        run = subprocess.run(["bash", "-o", "pipefail", "-c", cmd], cwd=tmp_path, env=env,
                             capture_output=True, text=True, timeout=120)
        assert run.returncode == 0, f"sim/README.md: `{cmd}` failed ({run.returncode}): {run.stderr}"
    written = {p.name: p.read_bytes() for p in tmp_path.iterdir()}
    images = [gzip.decompress(b) if n.endswith(".gz") else b for n, b in written.items()]
    assert len(images) == len(shown + pipes) and all(i.startswith(b"P6\n") for i in images), \
        f"sim/README.md's commands wrote {sorted(written)}"


_DOCS = ["README.md", "host/README.md", "host/SCENE.md", "host/ANIM.md", "sim/README.md",
         "firmware/proto/PROTOCOL.md"]


def _doc_files() -> List[str]:
    globbed = [str(p.relative_to(REPO)) for pattern in ("firmware/**/README.md", "tests/**/README.md")
               for p in sorted(REPO.glob(pattern))]
    return _DOCS + [g for g in globbed if not g.startswith("build/")]


def _mentioned_paths(text: str) -> Set[str]:
    """Relative link targets, paths in backticks and paths under the tree's top folders."""
    links = {m.group(1) for m in re.finditer(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text)
             if "://" not in m.group(1) and not m.group(1).startswith("mailto:")}
    ticked = {m.group(1) for m in re.finditer(r"`([\w.-]+(?:/[\w.-]*)+)`", text)
              if re.search(r"\.\w+$|/$", m.group(1))}
    bare = {m.group(1).rstrip(".") for m in
            re.finditer(r"(?<![\w./-])((?:firmware|host|sim|tests|\.ci)/[\w./*<>-]*[\w/*>])", text)}
    return {p for p in links | ticked | bare if not p.startswith(("build/", ".venv/", "/"))}


@pytest.mark.parametrize("doc", _doc_files())
def test_docs_name_files_that_exist(doc: str) -> None:
    """Every relative link of the documentation, and every file or folder it names by its path
    (from the top of the tree, from its own folder, or, in host/, from host/), exists."""
    base = (REPO / doc).parent
    roots = [REPO, base] + ([REPO / "host"] if doc.startswith("host/") else [])
    missing = sorted(p for p in _mentioned_paths(_read(doc)) if "<" not in p
                     and not any(any(root.glob(p)) if "*" in p else (root / p).exists()
                                 for root in roots))
    assert not missing, f"{doc} names files that do not exist: {missing}"


def test_simulator_output_rules_are_stated_once() -> None:
    """fixel-sim's output files and exit status are described in sim/README.md alone, and
    PROTOCOL.md's "The simulator as a board", which describes serve's link, points there (it
    restated the temporary files, the exit status and play's refusals, and named neither
    --clock-step nor where the rest is)."""
    section = _read("firmware/proto/PROTOCOL.md").split("## The simulator as a board", 1)[1]
    section = section.split("\n## ", 1)[0]
    assert "](../../sim/README.md)" in section, "PROTOCOL.md's simulator section does not link sim/README.md"
    assert "](../firmware/proto/PROTOCOL.md)" in _read("sim/README.md")
    for fact in ("temporary file", "status 4", "status 2"):
        assert fact in _read("sim/README.md"), f"sim/README.md no longer says {fact!r}"
        assert fact not in section, f"PROTOCOL.md's simulator section restates {fact!r}"


def test_make_help_lists_the_readme_targets() -> None:
    """`make help` (the default goal) prints the targets README.md shows: its first commands and
    its table of other targets (it left out `make golden-record`)."""
    readme = _read("README.md")
    first = _code_blocks(readme, "sh")[0]
    shown = re.findall(r"^make ([\w-]+)", first, re.M)
    table = readme.split("## Other targets", 1)[1].split("\n## ", 1)[0]
    shown += re.findall(r"^\| `make ([\w-]+)` \|", table, re.M)
    out = subprocess.run(["make", "--no-print-directory", "-C", str(REPO), "help"],
                         capture_output=True, text=True, timeout=60, check=True).stdout
    listed = re.findall(r"^make ([\w-]+)\s", out, re.M)
    assert sorted(listed) == sorted(shown), \
        f"make help lists {listed}; README.md shows {shown}"


def test_host_readme_first_examples_run(tmp_path: Path) -> None:
    """host/README.md's first shell commands and its first Python example run as shown
    against the simulator (the example's teapot.obj read as host/tests/data/tetra.obj), and
    the example's comments say what it prints."""
    import os

    from conftest import BUILD, require

    sim = BUILD / "o2" / "fixel-sim"
    require(sim.exists(), f"{sim} not built (make build/o2/fixel-sim)")
    text = _read("host/README.md")
    shell = [ln.split("#")[0].strip() for ln in _code_blocks(text, "sh")[0].strip().splitlines()]
    assert shell[0] == "make venv build/o2/fixel-sim", shell[0]
    argv = shlex.split(shell[1])
    assert argv[0] == ".venv/bin/fixel"
    env = dict(os.environ, FIXEL_SIM=str(sim))
    out = tmp_path / Path(argv[argv.index("-o") + 1]).name
    argv = [sys.executable, "-m", "fixel"] + [str(REPO / a) if a.startswith("host/") else a
                                              for a in argv[1:]]
    argv[argv.index("-o") + 1] = str(out)
    subprocess.run(argv, check=True, env=env, timeout=120, capture_output=True)
    assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"

    example = _code_blocks(text, "python")[0]
    example = example.replace('"teapot.obj"', repr(str(REPO / "host/tests/data/tetra.obj")))
    example += "\nassert rgb.shape == (64, 128, 3) and str(rgb.dtype) == 'uint8'\n" \
               "assert (raw.to_rgb() == rgb).all()\n"
    run = subprocess.run([sys.executable, "-c", example], cwd=REPO, env=env, timeout=120,
                         capture_output=True, text=True)
    assert run.returncode == 0, f"host/README.md's Python example failed: {run.stderr}"
    lines = run.stdout.splitlines()
    assert lines[0].startswith("centred on (") and ", scaled by " in lines[0], lines
    assert lines[1] == "GRAY4 4096", lines


def test_template_readme_names_the_shared_code_the_port_uses() -> None:
    """Each shared file (`../common/...`) the template's board.c names is named by the
    porting steps too (the bounded UART send, `../common/uart_tx.h`, was not: a port that
    followed the steps wrote a link_write that a stuck UART hangs)."""
    base = "firmware/boards/template/"
    named = set(re.findall(r"\.\./common/[\w.]+", _read(base + "board.c")))
    assert named, f"{base}board.c names no shared file"
    missing = sorted(n for n in named if f"`{n}`" not in _read(base + "README.md"))
    assert not missing, f"{base}README.md does not name {missing}"
