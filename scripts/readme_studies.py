#!/usr/bin/env python3
"""Reruns the two studies the README shows and puts their results in it.

    python3 scripts/readme_studies.py

runs `catra study run` on studies/speed-accuracy.toml, repeatability.toml and
quest-vs-paper.toml (into catra-out/), copies the speed-against-accuracy
charts to docs/images/, and replaces the repeatability and quest-against-paper
tables between the README's markers.
"""
import csv
import pathlib
import shutil
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
CATRA = ROOT / "build/apps/catra"
BEGIN, END = "<!-- repeatability:begin -->", "<!-- repeatability:end -->"
QBEGIN, QEND = "<!-- quest-vs-paper:begin -->", "<!-- quest-vs-paper:end -->"


def replace_between(text, begin, end, body):
    head, rest = text.split(begin, 1)
    _, tail = rest.split(end, 1)
    return head + begin + "\n" + body + "\n" + end + tail


def quest_vs_paper_table(out):
    """Final checkpoint of every session: eye by eye, paper against quest."""
    rows = [r for r in csv.DictReader(open(out / "sessions.csv")) if r["checkpoint"] == "final"]
    by = {}
    for r in rows:
        by.setdefault((r["member"], r["prototype"]), {})[r["strategy"]] = r
    f = lambda x, d=3: f"{float(x):.{d}f}" if x else "-"
    lines = ["| eye | prototype | responses paper / quest | minutes paper / quest | Dice paper / quest | attenuation error, opaque cells | beta error | log sigma error | contrast error |",
             "|---|---|---:|---:|---:|---:|---:|---:|---:|"]
    for (eye, proto), s in by.items():
        p, q = s.get("paper"), s.get("quest")
        if not p or not q:
            continue
        pair = lambda k, d=3: f"{f(p[k], d)} / {f(q[k], d)}"
        lines.append(f"| {eye} | {proto} | {p['responses']} / {q['responses']} | {pair('minutes', 1)} | {pair('opacity_dice')} | "
                     f"{pair('attenuation_mae_opaque')} | {pair('beta_mae_opaque')} | {pair('log_sigma_mae_opaque')} | {pair('contrast_mae_opaque')} |")
    return "\n".join(lines)


def study(name):
    out = ROOT / "catra-out" / name
    # Start afresh: a study folder resumes, and old records would be reused.
    shutil.rmtree(out, ignore_errors=True)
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
    qvp = study("quest-vs-paper")
    readme = ROOT / "README.md"
    text = replace_between(readme.read_text(), BEGIN, END, "\n".join(lines))
    text = replace_between(text, QBEGIN, QEND, quest_vs_paper_table(qvp))
    readme.write_text(text)
    print("updated README.md and docs/images/")


if __name__ == "__main__":
    main()
