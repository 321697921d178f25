#!/usr/bin/env python3
"""Writes the command reference of docs/cli.md (between the markers
<!-- cli-reference:begin --> and <!-- cli-reference:end -->): the --help of
every catra command, as the binary prints it. Run after changing an option:

    python3 scripts/docs_cli_reference.py [build/apps/catra]

The test Cli.EveryHelpSaysCatraTakesQuietAndIsInTheCliPage fails when an
option of some --help is not in docs/cli.md.
"""
import os
import subprocess
import sys

from readme_markers import update_page

PAGE = "docs/cli.md"
COMMANDS = ["screen", "truth", "score", "study run", "study repeatability", "quest", "calibrate", "display",
            "export", "render", "report"]


def main():
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    catra = sys.argv[1] if len(sys.argv) > 1 else os.path.join(root, "build", "apps", "catra")
    parts = ["Generated from each command's `--help` by `scripts/docs_cli_reference.py`.", ""]
    for command in COMMANDS:
        text = subprocess.run([catra] + command.split() + ["--help"], check=True, capture_output=True,
                              text=True).stdout.rstrip()
        parts += [f"#### `catra {command}`", "", "```text", text, "```", ""]
    update_page(os.path.join(root, PAGE), {"cli-reference": "\n".join(parts)})


if __name__ == "__main__":
    main()
