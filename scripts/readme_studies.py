#!/usr/bin/env python3
"""Reruns the studies docs/evaluation.md shows and puts their results in it.

    python3 scripts/readme_studies.py
    CATRA=/path/to/catra CATRA_THREADS=1 python3 scripts/readme_studies.py

runs `catra study run` on studies/speed-accuracy.toml, repeatability.toml and
quest-vs-paper.toml (into catra-out/), copies the speed-against-accuracy
charts to docs/images/ (and stamps them), replaces the repeatability table and the three-way
table of strategies paper, quest and bayes on the example eyes between the
markers of docs/evaluation.md (each stamped with the commit, the binary and
the machine), and prints a short summary with each study's wall time.
CATRA names the catra binary (default build/apps/catra); CATRA_THREADS, when
set, is passed as --threads (outputs are the same whatever the thread count).
"""
import csv
import os
import pathlib
import shutil
import statistics
import subprocess
import sys
import time

from readme_markers import stamp, update_page

ROOT = pathlib.Path(__file__).resolve().parent.parent
CATRA = pathlib.Path(os.environ.get("CATRA") or ROOT / "build/apps/catra")
THREADS = os.environ.get("CATRA_THREADS")
PAGE = "docs/evaluation.md"
STRATEGIES = ("paper", "quest", "bayes")


def final_sessions(out):
    """Final checkpoint of every session, keyed by (eye, prototype), then strategy."""
    rows = [r for r in csv.DictReader(open(out / "sessions.csv")) if r["checkpoint"] == "final"]
    by = {}
    for r in rows:
        by.setdefault((r["member"], r["prototype"]), {})[r["strategy"]] = r
    return by


def quest_vs_paper_table(out):
    """Final checkpoint of every session: eye by eye, paper / quest / bayes."""
    f = lambda x, d=3: f"{float(x):.{d}f}" if x else "-"
    cols = ["responses", "minutes", "Dice", "attenuation error, opaque cells", "beta error", "log sigma error", "contrast error"]
    names = " / ".join(STRATEGIES)
    lines = ["| eye | prototype | " + " | ".join(f"{c} {names}" for c in cols) + " |",
             "|---|---|" + "---:|" * len(cols)]
    for (eye, proto), s in final_sessions(out).items():
        if not all(k in s for k in STRATEGIES):
            continue
        three = lambda k, d=3: " / ".join(f(s[k2][k], d) for k2 in STRATEGIES)
        lines.append(f"| {eye} | {proto} | {' / '.join(s[k]['responses'] for k in STRATEGIES)} | {three('minutes', 1)} | "
                     f"{three('opacity_dice')} | {three('attenuation_mae_opaque')} | {three('beta_mae_opaque')} | "
                     f"{three('log_sigma_mae_opaque')} | {three('contrast_mae_opaque')} |")
    return "\n".join(lines)


def quest_vs_paper_summary(out):
    """Per prototype and strategy: total responses and minutes, median Dice and attenuation error."""
    by = final_sessions(out)
    med = lambda v: f"{statistics.median(v):.3f}" if v else "-"
    lines = []
    for proto in dict.fromkeys(p for _, p in by):
        for k in STRATEGIES:
            rs = [s[k] for (_, p), s in by.items() if p == proto and k in s]
            if not rs:
                continue
            lines.append(f"  {proto:9} {k:6} eyes {len(rs)}  responses {sum(int(r['responses']) for r in rs):6d}  "
                         f"minutes {sum(float(r['minutes']) for r in rs):7.1f}  "
                         f"median Dice {med([float(r['opacity_dice']) for r in rs])}  "
                         f"median attenuation error (opaque) {med([float(r['attenuation_mae_opaque']) for r in rs if r['attenuation_mae_opaque']])}")
    return "\n".join(lines)


def speed_accuracy_summary(out):
    """Median Dice and attenuation error (opaque cells) per arm at each response budget."""
    lines = []
    for r in csv.DictReader(open(out / "speed_accuracy.csv")):
        if r["budget_kind"] != "responses":
            continue
        att = r["attenuation_mae_opaque_median"]
        lines.append(f"  {r['prototype_strategy']:16} {float(r['budget']):6.0f} responses  "
                     f"Dice {float(r['dice_median']):.3f}  attenuation error (opaque) {float(att):.3f}" if att else
                     f"  {r['prototype_strategy']:16} {float(r['budget']):6.0f} responses  Dice {float(r['dice_median']):.3f}  attenuation error (opaque) -")
    return "\n".join(lines)


WALL = {}


def study(name):
    out = ROOT / "catra-out" / name
    # Start afresh: a study folder resumes, and old records would be reused.
    shutil.rmtree(out, ignore_errors=True)
    cmd = [str(CATRA), "study", "run", str(ROOT / "studies" / f"{name}.toml"), "--out", str(out), "--quiet"]
    if THREADS:
        cmd += ["--threads", THREADS]
    start = time.monotonic()
    r = subprocess.run(cmd)
    WALL[name] = time.monotonic() - start
    if r.returncode != 0:
        sys.exit(f"study {name} failed (exit {r.returncode})")
    print(f"study {name}: {WALL[name]:.0f} s wall", flush=True)
    return out


def main():
    sa = study("speed-accuracy")
    images = ROOT / "docs" / "images"
    images.mkdir(parents=True, exist_ok=True)
    charts = {"speed_accuracy_dice_vs_responses": "Dice of the opacity map against responses",
              "speed_accuracy_attenuation_vs_minutes": "Attenuation error against simulated minutes"}
    for chart in charts:
        shutil.copy(sa / f"{chart}.png", images / f"{chart}.png")
    charts_section = "\n\n".join([stamp(CATRA)] + [f"![{alt}](images/{chart}.png)" for chart, alt in charts.items()])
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
    measured = stamp(CATRA)
    update_page(ROOT / PAGE, {"repeatability": measured + "\n\n" + "\n".join(lines),
                              "quest-vs-paper": measured + "\n\n" + quest_vs_paper_table(qvp),
                              "speed-accuracy-charts": charts_section})
    print(f"updated {PAGE} and docs/images/")
    print("\nspeed-accuracy, medians at each response budget:")
    print(speed_accuracy_summary(sa))
    print("\nquest-vs-paper, final maps on the example eyes:")
    print(quest_vs_paper_summary(qvp))
    print("\nwall time: " + ", ".join(f"{k} {v:.0f} s" for k, v in WALL.items()))


if __name__ == "__main__":
    main()
