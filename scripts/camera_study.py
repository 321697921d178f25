#!/usr/bin/env python3
"""The camera observer on the example eyes, side by side with the standard
observer (the paper's section 5.1), and the paper's Figure 10.

For each example eye (tests/golden/eyes), each strategy (paper, quest,
bayes) and each observer (simulated: the standard observer; camera: the
camera behind the eye file's lens), one `catra screen` session on dual_lcd,
scored with `catra score` against `catra truth`. The example eyes are
tuning data: the figures are in-sample for the strategies (the evaluation
figures come from studies/eval-camera.toml). Figure 10: per cell, the
measured attenuation minus the true one, in 8-bit units (x 255), for the
camera's sessions: mean, RMS and the largest.

Prints Markdown tables; with --update-docs, replaces the tables between
the markers in docs/evaluation.md, each stamped with the commit, the binary
and the machine.

    python3 scripts/camera_study.py [--seed 3] [--update-docs]
"""
import argparse
import json
import math
import pathlib
import subprocess
import sys

from readme_markers import stamp, update_page

ROOT = pathlib.Path(__file__).resolve().parent.parent
PAGE = "docs/evaluation.md"
EYES = ["e1-healthy", "e2-nuclear", "e3-cortical", "e4-psc", "e5-scratch", "e6-uniform", "e7-spots-tired"]
STRATEGIES = ["paper", "quest", "bayes"]
OBSERVERS = ["simulated", "camera"]


def run(args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(map(str, args))}\n{r.stderr}")
    return r.stdout


def fmt(x, digits=2):
    return "-" if x is None else f"{x:.{digits}f}"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=3)
    ap.add_argument("--max-responses", type=int, default=3200)
    ap.add_argument("--catra", default=str(ROOT / "build/apps/catra"))
    ap.add_argument("--work", default=str(ROOT / "catra-out/camera-study"))
    ap.add_argument("--update-docs", action="store_true", help=f"write the tables into {PAGE}")
    a = ap.parse_args()
    work = pathlib.Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    rows, fig10 = [], []
    for eye in EYES:
        eye_file = ROOT / "tests/golden/eyes" / f"{eye}.toml"
        truth_file = work / f"{eye}-truth.json"
        run([a.catra, "truth", "--eye", eye_file, "--prototype", "dual_lcd", "--out", truth_file])
        truth = {(round(c["x_mm"], 4), round(c["y_mm"], 4)): c for c in json.loads(truth_file.read_text())["cells"]}
        for strategy in STRATEGIES:
            for observer in OBSERVERS:
                out = work / f"{eye}-{strategy}-{observer}"
                if not (out / "maps.json").exists():
                    run([a.catra, "screen", "--eye", eye_file, "--prototype", "dual_lcd", "--strategy", strategy,
                         "--observer", observer, "--seed", a.seed, "--max-responses", a.max_responses,
                         "--out", out, "--quiet", "--force"])
                score = json.loads(run([a.catra, "score", "--maps", out / "maps.json", "--truth", truth_file]))
                maps = json.loads((out / "maps.json").read_text())
                rows.append((eye, strategy, observer, score, maps))
                print(f"{eye} {strategy} {observer}: {score['responses']} responses", file=sys.stderr)
                if observer == "camera":
                    diffs = []
                    for c in maps["cells"]:
                        t = truth.get((round(c["x_mm"], 4), round(c["y_mm"], 4)))
                        if t and "attenuation" in c and "attenuation" in t:
                            diffs.append(255.0 * (c["attenuation"]["mean"] - t["attenuation"]["mean"]))
                    if diffs:
                        fig10.append((eye, strategy, len(diffs), sum(diffs) / len(diffs),
                                      math.sqrt(sum(d * d for d in diffs) / len(diffs)), max(diffs, key=abs)))

    lines = [f"Seed {a.seed}, prototype dual_lcd, at most {a.max_responses} responses; example eyes (in-sample "
             "for the strategies); `python3 scripts/camera_study.py`.", "",
             "| eye | strategy | observer | responses | minutes | opacity Dice | opacities (3+ cells) missed | attenuation MAE (opaque cells) | outcome |",
             "|---|---|---|---|---|---|---|---|---|"]
    for eye, strategy, observer, s, m in rows:
        lines.append(f"| {eye} | {strategy} | {observer} | {s['responses']} | {s['duration_s'] / 60:.1f} | "
                     f"{fmt(s.get('opacity_dice'))} | {s.get('opacities_missed', 0)} of {s.get('opacities_true', 0)} | "
                     f"{fmt(s.get('attenuation_mae_opaque'), 3)} | {m['summary']['cataract_present'].get('outcome', '-')} |")
    lines += ["", "The paper's Figure 10 with the camera: measured minus true attenuation per cell, 8-bit units (x 255).", "",
              "| eye | strategy | cells | mean | RMS | largest |", "|---|---|---|---|---|---|"]
    for eye, strategy, n, mean, rms, big in fig10:
        lines.append(f"| {eye} | {strategy} | {n} | {mean:+.1f} | {rms:.1f} | {big:+.0f} |")
    table = "\n".join(lines)
    print(table)

    # The evaluation cohort, from the two studies' final tables (run them first:
    # catra study run studies/eval-camera.toml --out catra-out/eval-camera, and
    # the same for eval-camera-standard).
    import csv
    ev = ["Run `catra study run studies/eval-camera.toml --out catra-out/eval-camera` and the same for "
          "`eval-camera-standard`, then `python3 scripts/camera_study.py --update-docs`.", "",
          "| strategy | observer | sessions (with cataract) | responses, median | minutes, median | Dice, median | "
          "attenuation MAE opaque, median | coverage90 opaque | opacities (3+ cells) missed | false clears |",
          "|---|---|---|---|---|---|---|---|---|---|"]
    have_eval = True
    for name, observer in (("eval-camera-standard", "simulated"), ("eval-camera", "camera")):
        f = ROOT / "catra-out" / name / "speed_accuracy_final.csv"
        if not f.exists():
            have_eval = False
            continue
        seen = set()
        for r in csv.DictReader(f.open()):
            if r["prototype_strategy"] in seen:
                continue
            seen.add(r["prototype_strategy"])
            ev.append(f"| {r['prototype_strategy'].split(' / ')[1]} | {observer} | {r['sessions']} ({r['with_cataract']}) | "
                      f"{float(r['responses_median']):.0f} | {float(r['minutes_median']):.1f} | {float(r['dice_median']):.2f} | "
                      f"{float(r['attenuation_mae_opaque_median']):.3f} | {float(r['attenuation_coverage90_opaque_mean']):.2f} | "
                      f"{r['opacities_missed']} of {r['opacities_true']} | {r['false_clear']} of {r['with_cataract']} |")
    eval_table = "\n".join(ev)
    print(eval_table)
    if a.update_docs:
        sections = {"camera-study": stamp(a.catra) + "\n\n" + table}
        if have_eval:
            # The studies ran before this script: the stamp says when their
            # tables were read, by which checkout and on which machine.
            sections["camera-eval"] = (stamp(a.catra, "Read from catra-out/eval-camera*/speed_accuracy_final.csv at")
                                       + "\n\n" + eval_table)
        update_page(ROOT / PAGE, sections)


if __name__ == "__main__":
    main()
