#!/usr/bin/env python3
"""The README and the pages under docs/ point only into the repository.

    python3 tests/docs/check_links.py REPO_ROOT

Every Markdown link and image target that is not a web address or an anchor
must name a file or folder of the repository (relative to the page, never
outside the root), and no page may send readers to `shared/` (the team's
notes, which a clone does not have). A link's `#anchor` into a page of
these must name one of its headings (GitHub's rule: lower case, punctuation
dropped, spaces as hyphens, `-1`, `-2` for repeats). docs/index.md, the map
of the pages, links every page under docs/. Exit 1 with one line per broken
link.
"""
import pathlib
import re
import sys

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def anchors(text):
    """The anchors GitHub gives the headings of TEXT (fenced code skipped)."""
    seen, names, fenced = {}, set(), False
    for line in text.splitlines():
        if line.startswith("```"):
            fenced = not fenced
        m = None if fenced else re.match(r"^#{1,6}\s+(.*?)\s*#*\s*$", line)
        if m:
            slug = re.sub(r"[^\w\- ]", "", m.group(1).lower()).replace(" ", "-")
            n = seen.get(slug, 0)
            seen[slug] = n + 1
            names.add(slug if n == 0 else f"{slug}-{n}")
    return names


def main():
    root = pathlib.Path(sys.argv[1]).resolve()
    pages = [root / "README.md"] + sorted((root / "docs").glob("*.md"))
    problems = []
    headings = {page.resolve(): anchors(page.read_text(encoding="utf-8")) for page in pages}
    for page in pages:
        text = page.read_text(encoding="utf-8")
        where = page.relative_to(root)
        for n, line in enumerate(text.splitlines(), 1):
            if re.search(r"(?<![\w/.-])shared/", line):
                problems.append(f"{where}:{n}: names shared/, which is not part of the repository")
            for target in LINK.findall(line):
                if re.match(r"^(https?:|mailto:|#)", target):
                    continue
                path = (page.parent / target.split("#", 1)[0]).resolve()
                if root not in path.parents and path != root:
                    problems.append(f"{where}:{n}: {target} leads outside the repository")
                elif not path.exists():
                    problems.append(f"{where}:{n}: {target} does not exist")
                elif "#" in target and path in headings and target.split("#", 1)[1] not in headings[path]:
                    problems.append(f"{where}:{n}: {target}: no such heading on that page")
    index = root / "docs" / "index.md"
    if index.exists():
        listed = {(index.parent / t.split("#", 1)[0]).resolve() for t in LINK.findall(index.read_text(encoding="utf-8"))}
        for page in pages[1:]:
            if page != index and page.resolve() not in listed:
                problems.append(f"docs/index.md: does not list {page.relative_to(root)}")
    else:
        problems.append("docs/index.md is missing (the map of the pages)")
    for p in problems:
        print(p)
    print(f"{len(pages)} pages, {len(problems)} broken links")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
