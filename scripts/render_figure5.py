#!/usr/bin/env python3
"""The paper's Figure 5 in simulation: what a session's measured maps show.

For each example eye (tests/golden/eyes): one `catra screen` session
(strategy bayes, prototype dual_lcd, the only one that measures PSFs, on a
seed nothing was tuned on), then `catra render` of each example scene three
ways:

  reference  from the eye file itself, sampled at 0.02 mm (the "photograph"
             through the same lens);
  truth      from the eye's truth maps on the prototype (the best any session
             on this lattice could do);
  measured   from the session's maps.json.

Prints a Markdown table of PSNR and SSIM against the reference (8-bit sRGB at
the scene's exposure; render/image_compare.h) and, with --update-docs,
replaces the table between the markers in docs/evaluation.md (stamped with
the commit, the binary and the machine) and writes the side by side
pictures (input | reference | measured) into docs/images/render/.

    python3 scripts/render_figure5.py [--seed 20261221] [--update-docs]
"""
import argparse
import json
import pathlib
import shutil
import subprocess
import sys

from readme_markers import stamp, update_page

ROOT = pathlib.Path(__file__).resolve().parent.parent
PAGE = "docs/evaluation.md"
EYES = ["e1-healthy", "e2-nuclear", "e3-cortical", "e4-psc", "e5-scratch", "e6-uniform", "e7-spots-tired"]
# (name, image, extra render options, exposure stops)
SCENES = [
    ("night driving, focused at infinity", "examples/scenes/night-driving.exr",
     ["--fov-deg", "60", "--accommodation", "0"], 3.0),
    ("reading chart at 0.4 m, focused at 0.67 m", "examples/scenes/reading-chart.png",
     ["--fov-deg", "28", "--depth-m", "0.4", "--accommodation", "1.5"], 0.0),
]
PICTURES = {("e2-nuclear", 0), ("e4-psc", 0), ("e3-cortical", 1)}


def run(args):
    r = subprocess.run([str(a) for a in args], capture_output=True, text=True)
    if r.returncode != 0:
        sys.exit(f"failed ({r.returncode}): {' '.join(map(str, args))}\n{r.stderr}")
    return r.stdout


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--seed", type=int, default=20261221)
    ap.add_argument("--catra", default=str(ROOT / "build/apps/catra"))
    ap.add_argument("--work", default=str(ROOT / "catra-out/render-figure5"))
    ap.add_argument("--update-docs", action="store_true", help=f"write the table into {PAGE}")
    a = ap.parse_args()
    work = pathlib.Path(a.work)
    work.mkdir(parents=True, exist_ok=True)
    rows = []
    for eye in EYES:
        eye_file = ROOT / "tests/golden/eyes" / f"{eye}.toml"
        session = work / f"{eye}-session"
        if not (session / "maps.json").exists():
            run([a.catra, "screen", "--eye", eye_file, "--prototype", "dual_lcd", "--seed", a.seed,
                 "--out", session, "--quiet", "--force"])
        maps = json.loads((session / "maps.json").read_text())
        responses = maps["responses"]["total"]
        minutes = maps["duration_s"] / 60.0
        for si, (scene, image, opts, stops) in enumerate(SCENES):
            base = work / f"{eye}-scene{si}"
            ref = base / "reference"
            run([a.catra, "render", "--eye", eye_file, "--sample-mm", "0.02", "--image", ROOT / image, *opts,
                 "--out", ref, "--quiet"])
            scores = {}
            for kind, source in (("truth", ["--eye", eye_file, "--prototype", "dual_lcd"]),
                                 ("measured", ["--maps", session / "maps.json"])):
                out = base / kind
                run([a.catra, "render", *source, "--image", ROOT / image, *opts, "--out", out,
                     "--compare-to", ref / "view.exr", "--exposure-stops", stops, "--side-by-side", "--quiet"])
                scores[kind] = json.loads((out / "render.json").read_text())["compared_to"]
            rows.append((eye, responses, minutes, scene, scores["truth"], scores["measured"]))
            if a.update_docs and (eye, si) in PICTURES:
                dest = ROOT / "docs/images/render" / f"{eye}-{'night' if si == 0 else 'reading'}.png"
                dest.parent.mkdir(parents=True, exist_ok=True)
                src = base / "measured" / "side-by-side.png"
                if shutil.which("oiiotool"):
                    run(["oiiotool", src, "--resize", "50%", "-o", dest])
                else:
                    shutil.copyfile(src, dest)
            print(f"{eye} scene {si}: truth {scores['truth']['psnr_db']:.1f} dB, measured "
                  f"{scores['measured']['psnr_db']:.1f} dB", file=sys.stderr)

    def db(x):
        return "identical" if x is None else f"{x:.1f}"

    lines = [f"Seed {a.seed}, strategy bayes, prototype dual_lcd; PSNR (dB) and SSIM against the reference "
             "rendered from the eye file at 0.02 mm; `python3 scripts/render_figure5.py`.", "",
             "| eye | responses | minutes | scene | truth maps: PSNR | SSIM | measured maps: PSNR | SSIM |",
             "|---|---|---|---|---|---|---|---|"]
    for eye, resp, mins, scene, t, m in rows:
        lines.append(f"| {eye} | {resp} | {mins:.1f} | {scene} | {db(t['psnr_db'])} | {t['ssim']:.4f} | "
                     f"{db(m['psnr_db'])} | {m['ssim']:.4f} |")
    table = "\n".join(lines)
    print(table)
    if a.update_docs:
        update_page(ROOT / PAGE, {"render-figure5": stamp(a.catra) + "\n\n" + table})


if __name__ == "__main__":
    main()
