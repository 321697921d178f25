#!/usr/bin/env python3
"""Cross-check `catra truth` against the independent Python reference.

    compare_truth.py --catra build/apps/catra --seed N --count K --work DIR

Generates K random eyes (random_eyes.py) under DIR/eyes, runs
`catra truth --eye E --prototype P --out DIR/catra/E-P.json` for P = phone and
dual_lcd (and dlp_mask for pupils <= 1.2 mm) and the reference
(truth_reference.py, written to DIR/ref/E-P.json), matches cells by their
lattice index (x_mm, y_mm) / pitch (centres must lie within 1e-6 mm of the
lattice; plain rounding of x_mm to 1e-6 splits ties like 9 * 0.1380625) and
checks, per eye/prototype pair:

- header: schema, prototype, eye name; grid pitch and beam radius (1e-9);
  pupil_radius_mm equal to the eye's, every sd 0;
- the same set of cells (a cell within 1e-9 mm of the pupil circle may be on
  either side);
- |attenuation| difference <= 0.01;
- |psf_beta| difference <= max(0.01, 0.004 / (T + S)) where both are defined
  (beta = S / (T + S) is ill-conditioned when little light passes); psf_beta
  present exactly where T + S > 0 (a cell with T + S < 1e-3 may go either way);
- psf_sigma_deg relative difference <= 3% where truth sigma > 0.05 and
  S >= 0.001, plus, where scatterers of different sigma share the footprint,
  what a 0.002 error in a footprint mean can do to the ratio
  <s sigma^2> / <s> (see sigma_slack);
- contrast_threshold == min(1, C0 / (1 - beta)) with catra's own beta and the
  eye's C0 (1e-4);
- p_opaque == (attenuation >= 0.2) on catra's own numbers, and equal to the
  reference's unless the reference's a is within 0.01 of 0.2; the summary
  (area, centroid, cataract_present) consistent with catra's own cells.

Prints one line per pair and, last, exactly one line `N passed, M failed`.
Exit status 1 on any failure (a catra run that exits non-zero is a failure),
2 on bad usage.
"""

import argparse
import json
import math
import os
import subprocess
import sys
import time
from concurrent.futures import ProcessPoolExecutor

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)

import random_eyes  # noqa: E402
import truth_reference as tr  # noqa: E402

TOL_A = 0.01
TOL_BETA = 0.01
TOL_SIG_REL = 0.03
SIG_MIN = 0.05
TIE_MM = 1e-9
S_MIN = 1e-3      # sigma is not compared where the footprint's scatter S is below this
TS_MIN = 1e-3     # psf_beta may be present or not where T + S is below this
EPS_MEAN = 0.002  # accuracy asked of a footprint mean (share of the disk's area)


def sigma_slack(eye, xy, scale, rb, S, sigma):
    """How far Sigma = sqrt(<s sigma^2> / <s>) may move when the footprint
    means are off by EPS_MEAN: misplacing a share eps of the disk between
    scatterers of different sigma moves Sigma^2 by up to
    eps * s_max * (sigma_max^2 - sigma_min^2) / S.  Zero when one region
    does all the scattering (Sigma is then exact whatever the quadrature)."""
    x, y = xy[0] * scale, xy[1] * scale
    sig2 = []
    smax = 0.0
    for reg in eye["regions"]:
        if reg.s0 <= 0.0 or reg.const_over_disk(x, y, rb) == 0.0:
            continue
        sig2.append(reg.sigma ** 2)
        smax = max(smax, reg.s0)
    if len(sig2) < 2 or S <= 0.0 or sigma <= 0.0:
        return 0.0
    return EPS_MEAN * smax * (max(sig2) - min(sig2)) / (2.0 * S * sigma * sigma)


def ref_job(eye_path, proto, out, polyline_exact=True):
    t0 = time.time()
    eye = tr.load_eye(eye_path, polyline_exact=polyline_exact)
    raw = {}
    doc = tr.truth_maps(eye, proto, raw=raw)
    if out:
        tr.write_json(doc, out)
    pitch = doc["grid"]["pitch_mm"]
    rawk = {(int(round(x / pitch)), int(round(y / pitch))): v for (x, y), v in raw.items()}
    return doc, rawk, time.time() - t0


def key(c, pitch):
    """Lattice index (i, j) of a cell; None if (x_mm, y_mm) is more than 1e-6 mm
    off the lattice.  (Matching by the centre rounded to 1e-6 is the same thing
    except that it is fragile where i * pitch ends in a 5 at the 7th decimal.)"""
    x = float(c["x_mm"])
    y = float(c["y_mm"])
    i = int(round(x / pitch))
    j = int(round(y / pitch))
    if abs(x - i * pitch) > 1e-6 or abs(y - j * pitch) > 1e-6:
        return None
    return (i, j)


def _mean(c, k):
    v = c.get(k)
    if v is None:
        return None
    return float(v["mean"])


def compare(ref, rawk, cat, eye, proto):
    """Return (failures, notes, stats)."""
    fails = []
    notes = []
    st = {"da": 0.0, "db": 0.0, "ds": 0.0, "dc": 0.0, "n": 0}
    for k, want in (("schema", "catra.maps/1"), ("prototype", proto), ("eye", eye["name"])):
        if cat.get(k) != want:
            fails.append("%s is %r, want %r" % (k, cat.get(k), want))
    if cat.get("strategy") != "truth":
        notes.append("strategy %r" % cat.get("strategy"))
    pitch, rb = tr.prototype_geometry(proto)
    g = cat.get("grid", {})
    for k, want in (("pitch_mm", pitch), ("beam_radius_mm", rb)):
        got = g.get(k)
        if not isinstance(got, (int, float)) or abs(got - want) > 1e-9:
            fails.append("grid.%s %r, want %.12g" % (k, got, want))
    pr = cat.get("pupil_radius_mm", {})
    if not isinstance(pr.get("mean"), (int, float)) or abs(pr["mean"] - eye["pupil"]) > 1e-12 \
            or pr.get("sd") != 0:
        fails.append("pupil_radius_mm %r, want mean %r sd 0" % (pr, eye["pupil"]))

    scale = (1.0 - eye["c"] / eye["fe"]) / (1.0 - tr.DEFAULT_C / tr.DEFAULT_FE)

    def is_tie(k):
        return abs(math.hypot(k[0] * pitch * scale, k[1] * pitch * scale) - eye["pupil"]) <= TIE_MM

    def xy(k):
        return (k[0] * pitch, k[1] * pitch)

    rc = {key(c, pitch): c for c in ref["cells"]}
    cc = {}
    offlattice = []
    for c in cat.get("cells", []):
        k = key(c, pitch)
        if k is None:
            offlattice.append((c.get("x_mm"), c.get("y_mm")))
            continue
        if k in cc:
            fails.append("duplicate cell %r" % (k,))
        cc[k] = c
    missing = [k for k in rc if k not in cc and not is_tie(k)]
    extra = [k for k in cc if k not in rc and not is_tie(k)]
    if offlattice:
        fails.append("%d cells off the lattice (i, j) * pitch, e.g. %r" % (len(offlattice), offlattice[:3]))
    if missing:
        fails.append("%d cells missing from catra, e.g. %s" % (len(missing), ", ".join(
            "(%.6f, %.6f)" % xy(k) for k in sorted(missing)[:3])))
    if extra:
        fails.append("%d extra cells in catra, e.g. %s" % (len(extra), ", ".join(
            "(%.6f, %.6f)" % xy(k) for k in sorted(extra)[:3])))

    bad = {"a": [], "b": [], "s": [], "c": [], "keys": [], "op": [], "sd": []}
    c0 = eye["c0"]
    for k in sorted(set(rc) & set(cc)):
        kxy = xy(k)
        r = rc[k]
        c = cc[k]
        T, S, _ = rawk[k]
        st["n"] += 1
        for m in ("attenuation", "psf_beta", "psf_sigma_deg", "contrast_threshold"):
            if m in c and (not isinstance(c[m], dict) or c[m].get("sd") != 0):
                bad["sd"].append((kxy, m, c[m]))
        ar, ac = _mean(r, "attenuation"), _mean(c, "attenuation")
        if ac is None or _mean(c, "psf_sigma_deg") is None or _mean(c, "contrast_threshold") is None:
            bad["keys"].append((kxy, "attenuation/psf_sigma_deg/contrast_threshold missing"))
            continue
        da = abs(ar - ac)
        st["da"] = max(st["da"], da)
        if da > TOL_A:
            bad["a"].append((da, kxy, ar, ac))
        br, bc = _mean(r, "psf_beta"), _mean(c, "psf_beta")
        if (br is None) != (bc is None):
            if T + S >= TS_MIN:
                bad["keys"].append((kxy, "psf_beta %s in catra, T+S=%.3g" % (
                    "missing" if bc is None else "present", T + S)))
        elif br is not None:
            db = abs(br - bc)
            st["db"] = max(st["db"], db)
            tol = max(TOL_BETA, 0.004 / (T + S))
            if db > tol:
                bad["b"].append((db, kxy, br, bc, tol))
        sr, sc = _mean(r, "psf_sigma_deg"), _mean(c, "psf_sigma_deg")
        if sr > SIG_MIN and S >= S_MIN:
            ds = abs(sc - sr) / sr
            st["ds"] = max(st["ds"], ds)
            tol = TOL_SIG_REL + sigma_slack(eye, kxy, scale, rb, S, sr)
            if ds > tol:
                bad["s"].append((ds, kxy, sr, sc, tol))
            elif ds > TOL_SIG_REL:
                st["sig_slack"] = st.get("sig_slack", 0) + 1
        cv = _mean(c, "contrast_threshold")
        if bc is not None:
            want = 1.0 if bc >= 1.0 else min(1.0, c0 / (1.0 - bc))
            dc = abs(cv - want)
            st["dc"] = max(st["dc"], dc)
            if dc > 1e-4 * max(1.0, want):
                bad["c"].append((dc, kxy, want, cv))
        elif abs(cv - 1.0) > 1e-9:
            notes.append("cell %r: no beta (T+S=0), contrast %r (reference: 1)" % (kxy, cv))
        po = c.get("p_opaque")
        if not isinstance(po, (int, float)) or po not in (0, 1):
            bad["op"].append((kxy, "p_opaque %r not 0/1" % (po,)))
        else:
            if abs(ac - tr.OPACITY_CRITERION) > 1e-9 and po != (1 if ac >= tr.OPACITY_CRITERION else 0):
                bad["op"].append((kxy, "p_opaque %r but catra a=%.6f" % (po, ac)))
            if po != r["p_opaque"] and abs(ar - tr.OPACITY_CRITERION) > TOL_A:
                bad["op"].append((kxy, "p_opaque %r, reference %r (a_ref=%.4f)" % (po, r["p_opaque"], ar)))

    if bad["a"]:
        w = sorted(bad["a"], reverse=True)[:3]
        fails.append("attenuation off at %d cells, worst %s" % (len(bad["a"]), "; ".join(
            "(%.4f,%.4f) ref %.4f catra %.4f" % (k[0], k[1], ar, ac) for _, k, ar, ac in w)))
    if bad["b"]:
        w = sorted(bad["b"], reverse=True)[:3]
        fails.append("psf_beta off at %d cells, worst %s" % (len(bad["b"]), "; ".join(
            "(%.4f,%.4f) ref %.4f catra %.4f tol %.3f" % (k[0], k[1], br, bc, t) for _, k, br, bc, t in w)))
    if bad["s"]:
        w = sorted(bad["s"], reverse=True)[:3]
        fails.append("psf_sigma_deg off at %d cells, worst %s" % (len(bad["s"]), "; ".join(
            "(%.4f,%.4f) ref %.4f catra %.4f tol %.1f%%" % (k[0], k[1], sr, sc, 100 * t)
            for _, k, sr, sc, t in w)))
    if bad["c"]:
        w = sorted(bad["c"], reverse=True)[:3]
        fails.append("contrast_threshold != min(1, C0/(1-beta)) (C0=%g) at %d cells, e.g. %s" % (
            c0, len(bad["c"]), "; ".join("(%.4f,%.4f) want %.5f got %.5f" % (k[0], k[1], wv, cv)
                                         for _, k, wv, cv in w)))
    for what in ("keys", "op", "sd"):
        if bad[what]:
            fails.append("%s: %d cells, e.g. %s" % (
                {"keys": "map keys", "op": "p_opaque", "sd": "sd not 0"}[what],
                len(bad[what]), "; ".join(repr(x) for x in bad[what][:3])))

    if st.get("sig_slack"):
        notes.append("psf_sigma_deg beyond 3%% at %d cells, within the slack for mixed "
                     "scatterers (sigma_slack)" % st["sig_slack"])
    # summary consistency with catra's own cells
    sm = cat.get("summary", {})
    op = [xy(k) for k, c in cc.items() if c.get("p_opaque") == 1]
    area = len(op) * pitch * pitch
    got_area = sm.get("opacity_area_mm2")
    if not isinstance(got_area, (int, float)) or abs(got_area - area) > 1e-6 * max(1.0, area):
        fails.append("summary.opacity_area_mm2 %r, catra's own cells give %.6f" % (got_area, area))
    cen = sm.get("opacity_centroid_mm")
    if op:
        want = (sum(k[0] for k in op) / len(op), sum(k[1] for k in op) / len(op))
        if not isinstance(cen, list) or len(cen) != 2 or \
                max(abs(cen[0] - want[0]), abs(cen[1] - want[1])) > 1e-5:
            fails.append("summary.opacity_centroid_mm %r, catra's own cells give [%.5f, %.5f]" % (
                cen, want[0], want[1]))
    elif cen is not None:
        fails.append("summary.opacity_centroid_mm %r with no opaque cell" % (cen,))
    cp = sm.get("cataract_present", {})
    if cp.get("decision") is not (area > 0) or cp.get("p") != (1 if area > 0 else 0):
        fails.append("summary.cataract_present %r, area %.6f" % (cp, area))
    ref_area = ref["summary"]["opacity_area_mm2"]
    if abs(ref_area - area) > 1e-9:
        notes.append("area ref %.4f catra %.4f" % (ref_area, area))
    return fails, notes, st


def main(argv=None):
    ap = argparse.ArgumentParser(description="Cross-check catra truth against the reference.")
    ap.add_argument("--catra", required=True)
    ap.add_argument("--seed", type=int, required=True)
    ap.add_argument("--count", type=int, required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--extra-eye", action="append", default=[], metavar="FILE",
                    help="also check this eye file (repeatable), e.g. shared/eyes/*.toml")
    ap.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    ap.add_argument("--timeout", type=float, default=120.0, help="per catra run, seconds")
    ap.add_argument("--polyline-distance", choices=("exact", "approx"), default="exact",
                    help="the reference's reading of the signed distance inside a polyline "
                         "(see truth_reference.py); default exact")
    args = ap.parse_args(argv)
    catra = os.path.abspath(args.catra)
    if not (os.path.isfile(catra) and os.access(catra, os.X_OK)):
        print("compare_truth.py: --catra %s: not an executable file" % args.catra, file=sys.stderr)
        return 2
    t_start = time.time()
    eyedir = os.path.join(args.work, "eyes")
    catdir = os.path.join(args.work, "catra")
    refdir = os.path.join(args.work, "ref")
    for d in (eyedir, catdir, refdir):
        os.makedirs(d, exist_ok=True)
    paths = random_eyes.generate(args.seed, args.count, eyedir) + \
        [os.path.abspath(p) for p in args.extra_eye]
    pairs = []
    eyes = {}
    for p in paths:
        eye = tr.load_eye(p)
        eyes[p] = eye
        protos = ["phone", "dual_lcd"] + (["dlp_mask"] if eye["pupil"] <= 1.2 else [])
        for proto in protos:
            stem = "%s-%s.json" % (os.path.splitext(os.path.basename(p))[0], proto)
            pairs.append((p, proto, os.path.join(catdir, stem), os.path.join(refdir, stem)))

    passed = failed = 0
    with ProcessPoolExecutor(max_workers=max(1, args.jobs)) as pool:
        exact = args.polyline_distance == "exact"
        futs = [pool.submit(ref_job, p, proto, rout, exact) for p, proto, _, rout in pairs]
        cat_res = []
        for p, proto, cout, _ in pairs:
            if os.path.exists(cout):
                os.remove(cout)
            t0 = time.time()
            try:
                pr = subprocess.run([catra, "truth", "--eye", p, "--prototype", proto, "--out", cout],
                                    capture_output=True, text=True, timeout=args.timeout)
                cat_res.append((pr.returncode, pr.stderr.strip(), time.time() - t0))
            except subprocess.TimeoutExpired:
                cat_res.append((None, "timed out after %gs" % args.timeout, time.time() - t0))
            except OSError as exc:
                cat_res.append((None, "could not run: %s" % exc, time.time() - t0))
        for (p, proto, cout, rout), fut, (rc, err, tc) in zip(pairs, futs, cat_res):
            eye = eyes[p]
            ref, rawk, trf = fut.result()
            label = "%s %-8s" % (eye["name"], proto)
            if rc != 0:
                failed += 1
                print("FAIL %s catra exit %s: %s" % (label, rc, err[-300:]))
                continue
            try:
                with open(cout) as f:
                    cat = json.load(f)
            except (OSError, ValueError) as exc:
                failed += 1
                print("FAIL %s catra output unreadable: %s" % (label, exc))
                continue
            fails, notes, st = compare(ref, rawk, cat, eye, proto)
            line = "%s %s cells=%d max|da|=%.5f max|dbeta|=%.5f max_rel_dsigma=%.2f%% " \
                   "max|dcontrast|=%.2g [catra %.2fs, ref %.2fs]" % (
                       "FAIL" if fails else "PASS", label, st["n"], st["da"], st["db"],
                       100 * st["ds"], st["dc"], tc, trf)
            print(line)
            for n in notes[:3]:
                print("     note: %s" % n)
            if fails:
                failed += 1
                for fl in fails:
                    print("     - %s" % fl)
                if any(r.shape == "polyline" for r in eye["regions"]):
                    aref, arawk, _ = ref_job(p, proto, None, polyline_exact=not exact)
                    f2, _, st2 = compare(aref, arawk, cat, eye, proto)
                    print("     (with the reference's --polyline-distance %s: %s, max|da|=%.5f)" % (
                        "exact" if not exact else "approx",
                        "agrees" if not f2 else "%d failures" % len(f2), st2["da"]))
            else:
                passed += 1
    print("     total %.1fs" % (time.time() - t_start))
    print("%d passed, %d failed" % (passed, failed))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
