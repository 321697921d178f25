#!/usr/bin/env python3
"""Reruns the two studies the README shows and puts their results in it.

    python3 scripts/readme_studies.py

runs `catra study run studies/speed-accuracy.toml` and
`catra study run studies/repeatability.toml` (into catra-out/), copies the
speed-against-accuracy charts to docs/images/, and replaces the repeatability
table between the README's markers.
"""
import csv
import pathlib
import shutil
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
CATRA = ROOT / "build/apps/catra"
BEGIN, END = "<!-- repeatability:begin -->", "<!-- repeatability:end -->"


def study(name):
    out = ROOT / "catra-out" / name
    r = subprocess.run([str(CATRA), "study", "run", str(ROOT / "studies" / f"{name}.toml"), "--out", str(out), "--quiet"])
    if r.returncode != 0:
        sys.exit(f"study {name} failed")
    return out


def main():
    sa = study("speed-accuracy")
    images = ROOT / "docs" / "images"
    images.mkdir(parents=True, exist_ok=True)
    for chart in ("speed_accuracy_dice_vs_responses", "speed_accuracy_attenuation_vs_minutes"):
        shutil.copy(sa / f"{chart}.png", images / f"{chart}.png")
    rep = study("repeatability")
    rows = list(csv.DictReader(open(rep / "repeatability.csv")))
    lines = ["| measure | subjects x sessions | within-subject SD | coefficient of repeatability | ICC | Bland-Altman mean difference | 95% limits of agreement |",
             "|---|---:|---:|---:|---:|---:|---|"]
    f = lambda x: f"{float(x):.3f}" if x else "-"
    for r in rows:
        lines.append(f"| {r['measure']} ({r['unit']}) | {r['subjects']} x {r['repeats']} | {f(r['within_subject_sd'])} | "
                     f"{f(r['coefficient_of_repeatability'])} | {f(r['icc'])} | {f(r['bland_altman_mean_difference'])} | "
                     f"{f(r['bland_altman_lower_limit'])} .. {f(r['bland_altman_upper_limit'])} |")
    readme = ROOT / "README.md"
    text = readme.read_text()
    head, rest = text.split(BEGIN, 1)
    _, tail = rest.split(END, 1)
    readme.write_text(head + BEGIN + "\n" + "\n".join(lines) + "\n" + END + tail)
    print("updated README.md and docs/images/")


if __name__ == "__main__":
    main()
