#!/usr/bin/env python3
"""The generated sections of the Markdown pages: the text between
`<!-- NAME:begin -->` and `<!-- NAME:end -->` of a page, written whole by the
script that measures it (paper_scores.py, render_figure5.py,
camera_study.py and readme_studies.py into docs/evaluation.md,
docs_cli_reference.py into docs/cli.md). One implementation, so that every
script refuses a page whose markers are missing, doubled or out of order the
same way, instead of writing into the wrong place. (The name is from when
these sections were in the README.)

    from readme_markers import stamp, update_page
    update_page(ROOT / "docs/evaluation.md", {"paper-scores": stamp(catra) + "\\n\\n" + table})

or from the shell, the body read from FILE (default: standard input):

    python3 scripts/readme_markers.py PAGE NAME [FILE]

stamp() says where a measurement came from: the tree's
`git describe --always --dirty`, the catra binary's `--version` and the
machine (`nproc` cores and the CPU model of /proc/cpuinfo).
"""
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent


def markers(name):
    return f"<!-- {name}:begin -->", f"<!-- {name}:end -->"


def replace_section(text, name, body):
    """TEXT with the section NAME's body replaced by BODY (its markers kept,
    each on a line of its own). ValueError unless both markers are there
    once, begin before end."""
    begin, end = markers(name)
    if text.count(begin) != 1 or text.count(end) != 1:
        raise ValueError(f"expected the markers {begin} and {end} once each "
                         f"(found {text.count(begin)} and {text.count(end)})")
    head, rest = text.split(begin, 1)
    if end not in rest:
        raise ValueError(f"{end} comes before {begin}")
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + body + "\n" + end + tail


def update_page(page, sections):
    """Replaces each section NAME -> BODY of SECTIONS in the page PAGE, all or
    none: a missing, doubled or reversed marker exits with a message and
    leaves the page as it was."""
    page = pathlib.Path(page)
    text = page.read_text()
    for name, body in sections.items():
        try:
            text = replace_section(text, name, body)
        except ValueError as e:
            raise SystemExit(f"{page}: {e}") from None
    page.write_text(text)


def _output(args, cwd=None):
    try:
        r = subprocess.run(args, capture_output=True, text=True, cwd=cwd)
    except OSError:
        return None
    return r.stdout.strip() if r.returncode == 0 and r.stdout.strip() else None


def commit():
    """The tree's `git describe --always --dirty`."""
    return _output(["git", "describe", "--always", "--dirty"], cwd=ROOT) or "unknown (not a git checkout)"


def machine():
    """`nproc` cores and the CPU model, e.g. "2 cores, AMD EPYC"."""
    cores = _output(["nproc"]) or "?"
    model = "CPU model unknown"
    try:
        for line in pathlib.Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{cores} cores (`nproc`), {model}"


def stamp(catra=None, lead="Measured at"):
    """One line for the top of a regenerated section: commit, binary, machine."""
    parts = [f"commit `{commit()}` (`git describe --always --dirty`)"]
    if catra is not None:
        version = _output([str(catra), "--version"])
        parts.append(f"binary `{version or catra}`")
    parts.append(f"machine: {machine()}")
    return f"{lead} " + "; ".join(parts) + "."


def main(argv):
    if len(argv) not in (3, 4):
        raise SystemExit("usage: readme_markers.py PAGE NAME [FILE]  (the body from FILE, else standard input)")
    body = pathlib.Path(argv[3]).read_text() if len(argv) == 4 else sys.stdin.read()
    update_page(argv[1], {argv[2]: body.rstrip("\n")})


if __name__ == "__main__":
    main(sys.argv)
