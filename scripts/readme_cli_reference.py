#!/usr/bin/env python3
"""Writes the README's command reference (between the markers
<!-- cli-reference:begin --> and <!-- cli-reference:end -->): the --help of
every catra command, as the binary prints it. Run after changing an option:

    python3 scripts/readme_cli_reference.py [build/apps/catra]

The test Cli.EveryOptionOfEveryCommandIsInTheReadme fails when an option of
some --help is not in the README.
"""
import os
import re
import subprocess
import sys

COMMANDS = ["screen", "truth", "score", "study run", "study repeatability", "quest", "calibrate", "display",
            "export", "render", "report"]


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    catra = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build", "apps", "catra")
    parts = ["<!-- cli-reference:begin -->",
             "Generated from each command's `--help` by `scripts/readme_cli_reference.py`.", ""]
    for command in COMMANDS:
        text = subprocess.run([catra] + command.split() + ["--help"], check=True, capture_output=True,
                              text=True).stdout.rstrip()
        parts += [f"#### `catra {command}`", "", "```text", text, "```", ""]
    parts.append("<!-- cli-reference:end -->")
    readme = os.path.join(root, "README.md")
    with open(readme) as f:
        s = f.read()
    block = "\n".join(parts)
    new, n = re.subn(r"<!-- cli-reference:begin -->.*?<!-- cli-reference:end -->", lambda m: block, s, flags=re.S)
    if n != 1:
        sys.exit("README.md: the cli-reference markers are missing")
    with open(readme, "w") as f:
        f.write(new)


if __name__ == "__main__":
    main()
