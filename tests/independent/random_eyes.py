#!/usr/bin/env python3
"""Random but valid eye files (eye-model.md section 2) for cross-checking truth maps.

    random_eyes.py --seed N --count K --out DIR

Deterministic for a given seed (random.Random(seed)).  Each eye mixes shapes
(ellipse, ring, polyline, polygon, image, uniform), overlapping regions, soft and
hard edges; pupils 1.0 .. 3.0 mm (every third eye 1.0 .. 1.2 mm, small enough for
the dlp_mask prototype); sometimes non-default cornea_to_lens_mm /
axial_length_mm and an [observer] contrast_threshold.  Image regions get small
PGM files (P5 or P2) beside the eye file, sometimes in a subfolder; the `file`
key is relative to the eye file.
"""

import argparse
import math
import os
import random
import sys

SHAPES = ["ellipse", "ring", "polyline", "polygon", "image", "uniform"]


def _f(v, nd=4):
    v = round(float(v), nd)
    if v == 0:
        v = 0.0
    return repr(v)


def _pt(p):
    return "[%s, %s]" % (_f(p[0]), _f(p[1]))


def _write_pgm(path, w, h, vals, maxval, binary):
    if binary:
        with open(path, "wb") as f:
            f.write(b"P5\n%d %d\n%d\n" % (w, h, maxval))
            f.write(bytes(vals))
    else:
        with open(path, "w") as f:
            f.write("P2\n# catra independent test image\n%d %d\n%d\n" % (w, h, maxval))
            for r in range(h):
                f.write(" ".join(str(v) for v in vals[r * w:(r + 1) * w]) + "\n")


def _image(rng, path):
    w = rng.randint(6, 24)
    h = w if rng.random() < 0.8 else rng.randint(6, 24)
    maxval = 255 if rng.random() < 0.8 else rng.choice([15, 100, 200])
    kind = rng.choice(["blobs", "blocks", "mixed"])
    blobs = [(rng.uniform(0, w), rng.uniform(0, h), rng.uniform(1.0, max(w, h) / 3.0),
              rng.uniform(0.4, 1.0)) for _ in range(rng.randint(1, 3))]
    vals = []
    for r in range(h):
        for c in range(w):
            if kind == "blocks":
                g = 1.0 if ((c * 4 // w) + (r * 3 // h)) % 2 == 0 and rng.random() < 0.9 else 0.0
                g *= rng.choice([1.0, 1.0, 0.5])
            else:
                g = 0.0
                for bx, by, bs, amp in blobs:
                    g += amp * math.exp(-((c + 0.5 - bx) ** 2 + (r + 0.5 - by) ** 2) / (2 * bs * bs))
                if kind == "mixed" and rng.random() < 0.1:
                    g = rng.choice([0.0, 1.0])
            vals.append(max(0, min(maxval, int(round(min(1.0, g) * maxval)))))
    _write_pgm(path, w, h, vals, maxval, binary=rng.random() < 0.7)


def _optical(rng, lines, allow_black=True):
    u = rng.random()
    if u < 0.08 and allow_black:
        t0, s0 = 0.0, rng.choice([0.0, round(rng.uniform(0.2, 1.0), 3)])
    elif u < 0.2:
        t0, s0 = rng.uniform(0.0, 0.9), 0.0
    else:
        t0 = rng.uniform(0.0, 0.9)
        s0 = rng.uniform(0.0, 1.0 - t0)
    t0 = round(t0, 3)
    s0 = round(min(s0, 1.0 - t0), 3)
    lines.append("transmission = %s" % _f(t0, 3))
    lines.append("scatter = %s" % _f(s0, 3))
    lines.append("scatter_sigma_deg = %s" % _f(rng.uniform(0.3, 3.0), 3))


def _edge(rng, lines):
    u = rng.random()
    if u < 0.25:
        lines.append("edge_mm = 0.0")
    elif u < 0.5:
        pass  # default 0.05
    else:
        lines.append("edge_mm = %s" % _f(rng.uniform(0.01, 0.3), 3))


def _centre(rng, R):
    r = R * math.sqrt(rng.random()) * 0.8
    a = rng.uniform(0, 2 * math.pi)
    return (r * math.cos(a), r * math.sin(a))


def _region(rng, shape, R, name, k, outdir):
    lines = ["", "[[opacity]]", 'shape = "%s"' % shape]
    if shape == "ellipse":
        lines.append("center_mm = %s" % _pt(_centre(rng, R)))
        lines.append("radii_mm = [%s, %s]" % (_f(rng.uniform(0.15, 1.2)), _f(rng.uniform(0.08, 1.0))))
        if rng.random() < 0.75:
            lines.append("angle_deg = %s" % _f(rng.uniform(-90, 180), 2))
        _edge(rng, lines)
    elif shape == "ring":
        lines.append("center_mm = %s" % _pt(_centre(rng, R)))
        r1 = rng.uniform(0.1, 1.0)
        lines.append("inner_radius_mm = %s" % _f(r1))
        lines.append("outer_radius_mm = %s" % _f(r1 + rng.uniform(0.1, 0.8)))
        _edge(rng, lines)
    elif shape == "polyline":
        n = rng.randint(2, 5)
        p = _centre(rng, R)
        a = rng.uniform(0, 2 * math.pi)
        pts = [p]
        for _ in range(n - 1):
            # sharp bends now and then, so that arms overlap
            a += rng.choice([rng.uniform(-0.8, 0.8), rng.uniform(2.2, 2.9) * rng.choice([-1, 1])])
            L = rng.uniform(0.3, 1.2)
            p = (p[0] + L * math.cos(a), p[1] + L * math.sin(a))
            pts.append(p)
        lines.append("points_mm = [%s]" % ", ".join(_pt(q) for q in pts))
        lines.append("width_mm = %s" % _f(rng.uniform(0.12, 0.5)))
        _edge(rng, lines)
    elif shape == "polygon":
        n = rng.randint(3, 7)
        c = _centre(rng, R)
        if rng.random() < 0.25 and n >= 5:
            # self-intersecting star {n/2}, n odd (even-odd leaves a hole in the middle)
            n = 5 if n < 7 else 7
            rr = rng.uniform(0.5, 1.2)
            step = 2
            pts = [(c[0] + rr * math.cos(2 * math.pi * (i * step % n) / n + 0.3),
                    c[1] + rr * math.sin(2 * math.pi * (i * step % n) / n + 0.3)) for i in range(n)]
        else:
            angs = sorted(rng.uniform(0, 2 * math.pi) for _ in range(n))
            pts = [(c[0] + rng.uniform(0.3, 1.1) * math.cos(t),
                    c[1] + rng.uniform(0.3, 1.1) * math.sin(t)) for t in angs]
        lines.append("points_mm = [%s]" % ", ".join(_pt(q) for q in pts))
        _edge(rng, lines)
    elif shape == "image":
        sub = "img" if rng.random() < 0.4 else ""
        fn = "%s-img%d.pgm" % (name, k)
        rel = sub + "/" + fn if sub else fn
        os.makedirs(os.path.join(outdir, sub) if sub else outdir, exist_ok=True)
        _image(rng, os.path.join(outdir, rel))
        lines.append('file = "%s"' % rel)
        lines.append("extent_mm = %s" % _f(rng.uniform(1.0, 2 * R + 0.5), 3))
    if shape == "uniform":
        t0 = round(rng.uniform(0.6, 0.95), 3)
        s0 = round(rng.uniform(0.0, 1.0 - t0), 3)
        lines.append("transmission = %s" % _f(t0, 3))
        lines.append("scatter = %s" % _f(s0, 3))
        lines.append("scatter_sigma_deg = %s" % _f(rng.uniform(0.3, 3.0), 3))
    else:
        _optical(rng, lines)
    return lines


def generate(seed, count, outdir):
    """Write `count` eyes into outdir; return their paths (in order)."""
    rng = random.Random(seed)
    os.makedirs(outdir, exist_ok=True)
    paths = []
    for idx in range(count):
        name = "rand-s%d-%d" % (seed, idx)
        if idx % 3 == 0:
            R = rng.uniform(1.0, 1.2)
        else:
            R = rng.uniform(1.0, 3.0)
        R = round(R, 3)
        lines = ['name = "%s"' % name, "", "[optics]", "pupil_radius_mm = %s" % _f(R, 3)]
        if rng.random() < 0.35:
            lines.append("cornea_to_lens_mm = %s" % _f(rng.uniform(0.3, 3.8), 3))
        if rng.random() < 0.35:
            lines.append("axial_length_mm = %s" % _f(rng.uniform(21.0, 27.0), 2))
        nreg = rng.choice([1, 2, 2, 3, 3, 4]) if rng.random() > 0.05 else 0
        shapes = []
        for k in range(nreg):
            if k == 0:
                shp = SHAPES[(seed + idx) % len(SHAPES)]
            else:
                shp = rng.choice(SHAPES[:5] * 3 + ["uniform"])
            if shp == "uniform" and "uniform" in shapes:
                shp = "ellipse"
            shapes.append(shp)
        for k, shp in enumerate(shapes):
            lines += _region(rng, shp, R, name, k, outdir)
        obs = []
        if rng.random() < 0.4:
            obs.append("contrast_threshold = %s" % _f(rng.uniform(0.02, 0.12), 3))
        if rng.random() < 0.25:
            obs.append("lapse_rate = 0.03")
        if obs:
            lines += ["", "[observer]"] + obs
        path = os.path.join(outdir, name + ".toml")
        with open(path, "w") as f:
            f.write("\n".join(lines) + "\n")
        paths.append(path)
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description="Write random valid eye files.")
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--count", type=int, required=True)
    ap.add_argument("--out", required=True)
    args = ap.parse_args(argv)
    for p in generate(args.seed, args.count, args.out):
        print(p)
    return 0


if __name__ == "__main__":
    sys.exit(main())
