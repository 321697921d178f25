#!/usr/bin/env python3
"""The README and the pages under docs/ point only into the repository.

    python3 tests/docs/check_links.py REPO_ROOT

Every Markdown link and image target that is not a web address or an anchor
must name a file or folder of the repository (relative to the page, never
outside the root), and no page may send readers to `shared/` (the team's
notes, which a clone does not have). Exit 1 with one line per broken link.
"""
import pathlib
import re
import sys

LINK = re.compile(r"!?\[[^\]]*\]\(([^)\s]+)(?:\s+\"[^\"]*\")?\)")


def main():
    root = pathlib.Path(sys.argv[1]).resolve()
    pages = [root / "README.md"] + sorted((root / "docs").glob("*.md"))
    problems = []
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
    for p in problems:
        print(p)
    print(f"{len(pages)} pages, {len(problems)} broken links")
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
