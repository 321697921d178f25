"""The README's generated sections: the text between `<!-- NAME:begin -->`
and `<!-- NAME:end -->`, written whole by the script that measures it
(paper_scores.py, render_figure5.py, camera_study.py, readme_studies.py,
readme_cli_reference.py). One implementation, so that every script refuses a
README whose markers are missing, doubled or out of order the same way,
instead of writing into the wrong place.

    from readme_markers import update_readme
    update_readme(ROOT / "README.md", {"paper-scores": table})
"""
import pathlib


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


def update_readme(path, sections):
    """Replaces each section NAME -> BODY of SECTIONS in the file PATH, all or
    none: a missing marker exits with a message and leaves the file as it was."""
    path = pathlib.Path(path)
    text = path.read_text()
    for name, body in sections.items():
        try:
            text = replace_section(text, name, body)
        except ValueError as e:
            raise SystemExit(f"{path}: {e}") from None
    path.write_text(text)
