#!/usr/bin/env python3
"""Scores of strategy `paper` on every example eye and prototype.

Runs `catra screen --strategy paper`, `catra truth` and `catra score` for each
example eye (../shared/eyes, else tests/golden/eyes) on each prototype, with
one seed, and prints a Markdown table: responses, simulated minutes, Dice,
attenuation error over the truly opaque cells. With --update-docs, replaces
the table between the markers in docs/evaluation.md, stamped with the
commit, the binary and the machine.

    python3 scripts/paper_scores.py [--seed 1] [--update-docs]
"""
import argparse
import json
import pathlib
import subprocess
import sys

from readme_markers import stamp, update_page

ROOT = pathlib.Path(__file__).resolve().parent.parent
PAGE = "docs/evaluation.md"


def run(args):
    r = subprocess.run(args, capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(args)}\n{r.stderr}")
    return r.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--catra", default=str(ROOT / "build/apps/catra"))
    ap.add_argument("--work", default=str(ROOT / "catra-out/paper-scores"))
    ap.add_argument("--update-docs", action="store_true", help=f"write the table into {PAGE}")
    a = ap.parse_args()

    eyes_dir = ROOT.parent / "shared" / "eyes"
    if not eyes_dir.is_dir():
        eyes_dir = ROOT / "tests" / "golden" / "eyes"
    eyes = sorted(eyes_dir.glob("*.toml"))
    work = pathlib.Path(a.work)
    rows = []
    for prototype in ("phone", "dual_lcd", "dlp_mask"):
        for eye in eyes:
            out = work / f"{eye.stem}-{prototype}"
            run([a.catra, "screen", "--quiet", "--force", "--strategy", "paper", "--eye", str(eye),
                 "--prototype", prototype, "--seed", str(a.seed), "--out", str(out)])
            run([a.catra, "truth", "--eye", str(eye), "--prototype", prototype, "--out", str(out / "truth.json")])
            s = json.loads(run([a.catra, "score", "--maps", str(out / "maps.json"), "--truth", str(out / "truth.json")]))
            maps = json.loads((out / "maps.json").read_text())
            mae = s.get("attenuation_mae_opaque")
            rows.append((eye.stem, prototype, s["responses"], s["duration_s"] / 60.0, s["opacity_dice"],
                         "-" if mae is None else f"{mae:.3f}", f"{s['attenuation_mae']:.3f}",
                         f"{s['pupil_error_mm']:.3f}", "; ".join(maps["summary"]["warnings"])))
            print(f"  {eye.stem} {prototype}: {s['responses']} responses", file=sys.stderr)

    lines = [f"Seed {a.seed}, default options; `python3 scripts/paper_scores.py` reproduces it.", "",
             "| eye | prototype | responses | simulated min | Dice | attenuation error, opaque cells | attenuation error, all cells | pupil error (mm) | warnings |",
             "|---|---|---:|---:|---:|---:|---:|---:|---|"]
    for r in rows:
        lines.append(f"| {r[0]} | {r[1]} | {r[2]} | {r[3]:.1f} | {r[4]:.3f} | {r[5]} | {r[6]} | {r[7]} | {r[8]} |")
    table = "\n".join(lines)
    print(table)
    if a.update_docs:
        update_page(ROOT / PAGE, {"paper-scores": stamp(a.catra) + "\n\n" + table})


if __name__ == "__main__":
    main()
