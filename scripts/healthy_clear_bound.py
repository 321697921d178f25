#!/usr/bin/env python3
"""A lower bound on the answers any design needs to clear a healthy eye.

    python3 scripts/healthy_clear_bound.py [--lapse 0.02] [--weber 0.08]

Issue 11 asks that a healthy eye be declared clear while the probability that
an opacity of 0.1 mm^2 at the opacity criterion (attenuation 0.2) was missed
stays under 5%. This prints how many answers that takes at the least, for any
choice of questions, under the standard observer of eye-model.md section 6.

The argument (docs/evaluation.md, "A bound on clearing a healthy eye"):

- Pack the probed disc (radius R - 0.2 mm: the beams keep two pupil SDs and
  their own radius from the edge) with N disjoint discs of 0.1 mm^2
  (hexagonal packing: N = 0.9069 * area / 0.1). H_k: an opacity at the
  criterion fills disc k, the rest clear; the prior puts q on "some H_k",
  evenly over k.
- "Clear" with P(missed) < 5% needs mean_k LR_k < 0.0526 (1 - q) / q, LR_k
  the likelihood ratio of H_k against the clear eye; by Jensen's inequality
  mean_k ln(1 / LR_k) must reach ln(1 / that), 2.94 nats for q = 0.5, and
  under a clear eye the expectation of ln(1 / LR_k) is the Kullback-Leibler
  evidence the answers carry against H_k.
- One answer's evidence against an opacity filling a share s of one beam's
  light, at the best stimulus level, is KL*(s). KL*(s) / s rises with s, so
  the total a footprint gives over all discs (shares summing to at most 1)
  is at most KL*(1): a footprint meeting one disc whole. Wider dots and
  group tests give less in total, not more. A brightness match has two
  footprints (test and reference): at most 2 KL*(1) per answer; a scan much
  less.
- Answers >= N * 2.94 / (2 KL*(1)).
"""
import argparse
import math


def phi(x):
    return 0.5 * math.erfc(-x / math.sqrt(2.0))


def kl(p, q):
    return p * math.log(p / q) + (1.0 - p) * math.log((1.0 - p) / (1.0 - q))


def brightness_kl(share, lapse, weber, criterion):
    """Best-level evidence of one brightness match against an opacity of
    attenuation `criterion` over `share` of the test beam's light."""
    d = -math.log(1.0 - criterion * share)
    best = 0.0
    for i in range(-2000, 2001):
        x = i * 0.002 * weber  # the match's log luminance ratio
        p0 = lapse / 2 + (1 - lapse) * phi(x / weber)
        p1 = lapse / 2 + (1 - lapse) * phi((x - d) / weber)
        best = max(best, kl(p0, p1))
    return best


def joint_match_kl(lapse, weber, criterion):
    """The most evidence one brightness answer gives against "the test beam
    at the criterion" plus against "the reference beam at the criterion",
    at one level (the bound's 2 KL*(1) takes each footprint's best level
    separately, which no single answer has)."""
    d = -math.log(1.0 - criterion)
    best = 0.0
    for i in range(-2000, 2001):
        x = i * 0.002 * weber
        p0 = lapse / 2 + (1 - lapse) * phi(x / weber)
        p_test = lapse / 2 + (1 - lapse) * phi((x - d) / weber)
        p_ref = lapse / 2 + (1 - lapse) * phi((x + d) / weber)
        best = max(best, kl(p0, p_test) + kl(p0, p_ref))
    return best


def scan_kl(share, lapse, threshold, sd, criterion):
    p0 = lapse / 2 + (1 - lapse) * phi(-threshold / sd)
    p1 = lapse / 2 + (1 - lapse) * phi((criterion * share - threshold) / sd)
    return kl(p0, p1)


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--lapse", type=float, default=0.02)
    ap.add_argument("--weber", type=float, default=0.08)
    ap.add_argument("--fading-threshold", type=float, default=0.3)
    ap.add_argument("--fading-sd", type=float, default=0.08)
    ap.add_argument("--criterion", type=float, default=0.2)
    ap.add_argument("--prior", type=float, default=0.5, help="prior probability of an opacity somewhere")
    ap.add_argument("--area-mm2", type=float, default=0.1, help="the smallest opacity that must not be missed")
    a = ap.parse_args()

    print("evidence per answer against an opacity over a share s of one beam (nats):")
    for s in (0.1, 0.25, 0.5, 0.75, 1.0):
        kb = brightness_kl(s, a.lapse, a.weber, a.criterion)
        ks = scan_kl(s, a.lapse, a.fading_threshold, a.fading_sd, a.criterion)
        print(f"  s = {s:4.2f}: brightness match {kb:.3f} (per unit share {kb / s:.3f}), scan {ks:.4f}")
    # The step of the argument that needs checking numerically: KL*(s) / s
    # rises with s on (0, 1].
    ratios = [brightness_kl(k / 40, a.lapse, a.weber, a.criterion) / (k / 40) for k in range(1, 41)]
    rising = all(b >= x for x, b in zip(ratios, ratios[1:]))
    print(f"KL*(s) / s rises on (0, 1] (40 steps): {'yes' if rising else 'NO: the bound below does not hold'}")
    k1 = brightness_kl(1.0, a.lapse, a.weber, a.criterion)
    need = math.log(1.0 / (0.05 / 0.95 * (1.0 - a.prior) / a.prior))
    print(f"evidence needed per disc: {need:.2f} nats; at most {2 * k1:.2f} per answer over all discs")
    print("pupil radius (mm)   discs   answers at least")
    for r in (1.3, 1.5, 1.8, 1.95, 2.0, 2.28, 2.5, 3.0, 4.0):
        n = 0.9069 * math.pi * (r - 0.2) ** 2 / a.area_mm2
        print(f"  {r:4.2f}              {n:5.0f}   {n * need / (2 * k1):5.0f}")
    # Two consequences (docs/evaluation.md, "Looking before concluding"):
    # the bound is loose by the factor below, and a covering of the disc by
    # beams whose own answers say clear (one answer says clear of at most one
    # of its two beams; Kershner: no covering by equal discs is thinner than
    # the hexagonal one, density 2 pi / sqrt(27)) needs this many times the
    # bound in matches alone.
    kj = joint_match_kl(a.lapse, a.weber, a.criterion)
    print(f"one answer against both its beams at one level: at most {kj:.2f} nats "
          f"(the bound's {2 * k1:.2f} is loose by {2 * k1 / kj:.2f})")
    hex_density = 2.0 * math.pi / math.sqrt(27.0)
    for share in (0.95, 1.0):
        print(f"a covering of {share:.0%} of the disc needs at least {share * hex_density / 0.9069 * 2 * k1 / need:.3f} "
              "times the bound in matches")


if __name__ == "__main__":
    main()
