#!/usr/bin/env python3
"""Independent reference implementation of the truth maps (eye-model.md section 5).

Written from the specs in shared/spec/ alone (eye-model.md sections 1-5 and
prototypes.md), in pure Python 3 standard library, to cross-check `catra truth`.

    truth_reference.py --eye FILE.toml --prototype dual_lcd|dlp_mask|phone --out FILE.json

Quadrature: the beam disk is tiled exactly by a polar layout of equal-area,
roughly square sub-cells (rings of width r_b/N).  Each sub-cell contributes its
area times the fields evaluated at its centroid, where every geometric region's
strength is *anti-aliased*: the edge ramp clamp(0.5 - d/edge, 0, 1) is averaged
analytically over a disk of the sub-cell's area, treating the boundary as
locally straight (d is an exact signed distance, so this is exact for a straight
boundary).  Regions whose strength is provably constant over the whole disk
(the signed distance is 1-Lipschitz) are not sampled at all.  With the default
rings (DEFAULT_RINGS: 10 for phone and dlp_mask, 16 for dual_lcd) T, S and the
attenuation agree with a brute-force 600x600 point grid to better than 1e-3,
typically 2e-4 (see --selftest).
"""

import argparse
import json
import math
import os
import sys

try:
    import tomllib
except ImportError:  # pragma: no cover
    sys.exit("truth_reference.py needs Python >= 3.11 (tomllib)")

R_F = 0.25                 # foveal spot radius, degrees (eye-model.md section 4)
DEFAULT_C = 0.5            # device's assumed cornea-to-lens distance, mm
DEFAULT_FE = 24.0          # device's assumed axial length, mm
DEFAULT_EDGE = 0.05
DEFAULT_C0 = 0.05
OPACITY_CRITERION = 0.2

# name: (pixel_pitch_mm p, layer_gap_mm f_m, lens_diopters D)
PROTOTYPES = {
    "dual_lcd": (0.280, 24.0, 20.0),
    "dlp_mask": (0.0625, 81.0, 16.0),
    "phone": (0.141, 40.0, 25.0),
}

OBSERVER_KEYS = {
    "lapse_rate", "fatigue_per_min", "pupil_judgment_sd_mm", "fading_threshold",
    "fading_sd", "weber_fraction", "contrast_threshold", "contrast_slope",
    "psf_strength_sd", "psf_width_sd", "fovea_radius_deg", "stiles_crawford_rho",
    "drift_mm_per_sqrt_min", "realign_threshold_mm", "response_time_s",
    "response_time_cv",
}


class EyeError(ValueError):
    pass


def prototype_geometry(name):
    p, fm, diopters = PROTOTYPES[name]
    fl = 1000.0 / diopters
    pitch = p * (fl / fm) * (1.0 - DEFAULT_C / DEFAULT_FE)
    rb = (p / 2.0) * (fl / fm)
    return pitch, rb


# ---------------------------------------------------------------------------
# anti-aliasing helpers: V is the normal coordinate of a uniform point in the
# unit disk, density (2/pi) sqrt(1 - v^2) on [-1, 1].

def _disk_cdf(z):
    """P(V < z): share of the unit disk on one side of a line at offset z."""
    if z <= -1.0:
        return 0.0
    if z >= 1.0:
        return 1.0
    return 0.5 + (z * math.sqrt(1.0 - z * z) + math.asin(z)) / math.pi


def _disk_H(x):
    """E[(x - V)_+]."""
    if x <= -1.0:
        return 0.0
    if x >= 1.0:
        return x
    return x * _disk_cdf(x) + (2.0 / (3.0 * math.pi)) * (1.0 - x * x) ** 1.5


def strength_point(d, e):
    """m = clamp(0.5 - d/e, 0, 1); e == 0 is a hard edge."""
    if e <= 0.0:
        return 1.0 if d < 0.0 else (0.5 if d == 0.0 else 0.0)
    v = 0.5 - d / e
    return 0.0 if v <= 0.0 else (1.0 if v >= 1.0 else v)


def strength_aa(d, e, rho):
    """Mean of the edge ramp over a disk of radius rho whose centre is at signed
    distance d from a (locally straight) boundary."""
    h = 0.5 * e
    if d >= h + rho:
        return 0.0
    if d <= -h - rho:
        return 1.0
    if e <= 0.0:
        return _disk_cdf(-d / rho)
    if e < 1e-9 * rho:
        return _disk_cdf(-d / rho)
    return (rho / e) * (_disk_H((h - d) / rho) - _disk_H((-h - d) / rho))


# ---------------------------------------------------------------------------
# geometry

def _seg_nearest(ax, ay, bx, by, x, y):
    """Nearest point of segment AB to (x, y) and the distance."""
    dx = bx - ax
    dy = by - ay
    l2 = dx * dx + dy * dy
    if l2 <= 0.0:
        return ax, ay, math.hypot(x - ax, y - ay)
    t = ((x - ax) * dx + (y - ay) * dy) / l2
    if t < 0.0:
        t = 0.0
    elif t > 1.0:
        t = 1.0
    nx = ax + t * dx
    ny = ay + t * dy
    return nx, ny, math.hypot(x - nx, y - ny)


def _seg_dist(ax, ay, bx, by, x, y):
    dx = bx - ax
    dy = by - ay
    l2 = dx * dx + dy * dy
    if l2 <= 0.0:
        return math.hypot(x - ax, y - ay)
    t = ((x - ax) * dx + (y - ay) * dy) / l2
    if t < 0.0:
        t = 0.0
    elif t > 1.0:
        t = 1.0
    return math.hypot(x - ax - t * dx, y - ay - t * dy)


def ellipse_distance_q1(e0, e1, y0, y1):
    """Distance from (y0, y1), y0, y1 >= 0, to the ellipse (x0/e0)^2 + (x1/e1)^2 = 1,
    e0 >= e1 > 0 (Eberly, 'Distance from a point to an ellipse'), root found by
    Newton's method started at a lower bound of the convex decreasing function."""
    if y1 > 0.0:
        if y0 > 0.0:
            z0 = y0 / e0
            z1 = y1 / e1
            g = z0 * z0 + z1 * z1 - 1.0
            if g == 0.0:
                return 0.0
            r0 = (e0 / e1) ** 2
            n0 = r0 * z0
            s = max(z1 - 1.0, n0 - r0)
            for _ in range(200):
                a0 = n0 / (s + r0)
                a1 = z1 / (s + 1.0)
                gs = a0 * a0 + a1 * a1 - 1.0
                if gs <= 0.0:
                    break
                dg = 2.0 * (a0 * a0 / (s + r0) + a1 * a1 / (s + 1.0))
                step = gs / dg
                s += step
                if step <= 1e-15 * max(1.0, abs(s)):
                    break
            x0 = r0 * y0 / (s + r0)
            x1 = y1 / (s + 1.0)
            return math.hypot(x0 - y0, x1 - y1)
        return abs(y1 - e1)
    numer0 = e0 * y0
    denom0 = e0 * e0 - e1 * e1
    if numer0 < denom0:
        xde0 = numer0 / denom0
        x0 = e0 * xde0
        x1 = e1 * math.sqrt(max(0.0, 1.0 - xde0 * xde0))
        return math.hypot(x0 - y0, x1)
    return abs(y0 - e0)


class Ellipse:
    def __init__(self, center, radii, angle_deg):
        self.cx, self.cy = center
        a, b = radii
        th = math.radians(angle_deg)
        self.c = math.cos(th)
        self.s = math.sin(th)
        self.a = a
        self.b = b
        hx = math.sqrt((a * self.c) ** 2 + (b * self.s) ** 2)
        hy = math.sqrt((a * self.s) ** 2 + (b * self.c) ** 2)
        self.bbox = (self.cx - hx, self.cx + hx, self.cy - hy, self.cy + hy)

    def sd(self, x, y):
        dx = x - self.cx
        dy = y - self.cy
        lx = dx * self.c + dy * self.s
        ly = -dx * self.s + dy * self.c
        a, b = self.a, self.b
        if a == b:
            return math.hypot(lx, ly) - a
        if a < b:
            a, b = b, a
            lx, ly = ly, lx
        d = ellipse_distance_q1(a, b, abs(lx), abs(ly))
        inside = (lx / a) ** 2 + (ly / b) ** 2 < 1.0
        return -d if inside else d

    sd_bound = sd


class Ring:
    def __init__(self, center, r_in, r_out):
        self.cx, self.cy = center
        self.r1 = r_in
        self.r2 = r_out
        self.bbox = (self.cx - r_out, self.cx + r_out, self.cy - r_out, self.cy + r_out)

    def sd(self, x, y):
        r = math.hypot(x - self.cx, y - self.cy)
        return max(r - self.r2, self.r1 - r)

    sd_bound = sd


class Polygon:
    def __init__(self, pts):
        self.pts = [tuple(p) for p in pts]
        n = len(self.pts)
        self.edges = [(self.pts[i][0], self.pts[i][1], self.pts[(i + 1) % n][0],
                       self.pts[(i + 1) % n][1]) for i in range(n)]
        xs = [p[0] for p in self.pts]
        ys = [p[1] for p in self.pts]
        self.bbox = (min(xs), max(xs), min(ys), max(ys))

    def sd(self, x, y):
        dmin = float("inf")
        inside = False
        for ax, ay, bx, by in self.edges:
            d = _seg_dist(ax, ay, bx, by, x, y)
            if d < dmin:
                dmin = d
            if (ay > y) != (by > y):
                xi = ax + (y - ay) * (bx - ax) / (by - ay)
                if x < xi:
                    inside = not inside
        return -dmin if inside else dmin

    sd_bound = sd


def _line_circle(px, py, qx, qy, cx, cy, r):
    """Intersections of segment PQ with the circle (c, r)."""
    dx = qx - px
    dy = qy - py
    fx = px - cx
    fy = py - cy
    a = dx * dx + dy * dy
    if a <= 0.0:
        return []
    b = 2.0 * (fx * dx + fy * dy)
    c = fx * fx + fy * fy - r * r
    disc = b * b - 4.0 * a * c
    if disc < 0.0:
        return []
    sq = math.sqrt(disc)
    out = []
    for t in ((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)):
        if -1e-12 <= t <= 1.0 + 1e-12:
            out.append((px + t * dx, py + t * dy))
    return out


def _seg_seg(p, q, u, v):
    (px, py), (qx, qy), (ux, uy), (vx, vy) = p, q, u, v
    rx, ry = qx - px, qy - py
    sx, sy = vx - ux, vy - uy
    den = rx * sy - ry * sx
    if abs(den) < 1e-300:
        return []
    t = ((ux - px) * sy - (uy - py) * sx) / den
    w = ((ux - px) * ry - (uy - py) * rx) / den
    if -1e-12 <= t <= 1.0 + 1e-12 and -1e-12 <= w <= 1.0 + 1e-12:
        return [(px + t * rx, py + t * ry)]
    return []


def _circle_circle(c1, c2, r):
    (x1, y1), (x2, y2) = c1, c2
    d = math.hypot(x2 - x1, y2 - y1)
    if d <= 1e-12 or d > 2.0 * r:
        return []
    a = d / 2.0
    h = math.sqrt(max(0.0, r * r - a * a))
    mx = x1 + (x2 - x1) * a / d
    my = y1 + (y2 - y1) * a / d
    ox = -(y2 - y1) * h / d
    oy = (x2 - x1) * h / d
    return [(mx + ox, my + oy), (mx - ox, my - oy)]


class Polyline:
    """Points within width/2 of the open polyline.  Outside, the signed distance
    is dist - width/2 (exact).  Inside, the exact distance to the boundary of the
    union of capsules is computed (it exceeds width/2 - dist at the inner side of
    bends and where the polyline comes back near itself) unless exact=False."""

    TOL = 1e-9

    def __init__(self, pts, width, exact=True):
        self.pts = [tuple(p) for p in pts]
        self.r = width / 2.0
        self.exact = exact
        self.segs = []
        for i in range(len(self.pts) - 1):
            (ax, ay), (bx, by) = self.pts[i], self.pts[i + 1]
            L = math.hypot(bx - ax, by - ay)
            if L > 0:
                ux, uy = (bx - ax) / L, (by - ay) / L
            else:
                ux, uy = 1.0, 0.0
            self.segs.append((ax, ay, bx, by, ux, uy, L))
        xs = [p[0] for p in self.pts]
        ys = [p[1] for p in self.pts]
        r = self.r
        self.bbox = (min(xs) - r, max(xs) + r, min(ys) - r, max(ys) + r)
        self.corners = self._corners() if exact else []

    def _dists(self, x, y):
        return [_seg_dist(s[0], s[1], s[2], s[3], x, y) for s in self.segs]

    def _on_union_boundary(self, x, y, k=None):
        r = self.r
        tol = self.TOL
        for j, s in enumerate(self.segs):
            d = _seg_dist(s[0], s[1], s[2], s[3], x, y)
            if d < r - tol:
                return False
            if j == k and d > r + tol:
                return False
        return True

    def _prims(self, k):
        ax, ay, bx, by, ux, uy, L = self.segs[k]
        r = self.r
        lines = []
        if L > 0:
            nx, ny = -uy, ux
            for sg in (1.0, -1.0):
                lines.append(((ax + sg * r * nx, ay + sg * r * ny),
                              (bx + sg * r * nx, by + sg * r * ny)))
        circles = [(ax, ay), (bx, by)]
        return lines, circles

    def _corners(self):
        r = self.r
        tol = self.TOL
        out = []
        n = len(self.segs)
        prims = [self._prims(k) for k in range(n)]
        for j in range(n):
            for k in range(j + 1, n):
                lj, cj = prims[j]
                lk, ck = prims[k]
                pts = []
                for l1 in lj:
                    for l2 in lk:
                        pts += _seg_seg(l1[0], l1[1], l2[0], l2[1])
                    for c in ck:
                        pts += _line_circle(l1[0][0], l1[0][1], l1[1][0], l1[1][1], c[0], c[1], r)
                for l2 in lk:
                    for c in cj:
                        pts += _line_circle(l2[0][0], l2[0][1], l2[1][0], l2[1][1], c[0], c[1], r)
                for c1 in cj:
                    for c2 in ck:
                        pts += _circle_circle(c1, c2, r)
                for (x, y) in pts:
                    sj, sk = self.segs[j], self.segs[k]
                    dj = _seg_dist(sj[0], sj[1], sj[2], sj[3], x, y)
                    dk = _seg_dist(sk[0], sk[1], sk[2], sk[3], x, y)
                    if abs(dj - r) <= tol * 10 and abs(dk - r) <= tol * 10 and \
                            self._on_union_boundary(x, y):
                        out.append((x, y))
        return out

    def sd_bound(self, x, y):
        """dist - r: exact outside, >= the exact signed distance inside."""
        dmin = float("inf")
        for s in self.segs:
            d = _seg_dist(s[0], s[1], s[2], s[3], x, y)
            if d < dmin:
                dmin = d
        return dmin - self.r

    def sd(self, x, y):
        r = self.r
        best = None
        bestd = float("inf")
        for s in self.segs:
            nx, ny, d = _seg_nearest(s[0], s[1], s[2], s[3], x, y)
            if d < bestd:
                bestd = d
                best = (nx, ny)
        if bestd >= r or not self.exact:
            return bestd - r
        return self.sd_inside(x, y, bestd, best)

    def sd_inside(self, x, y, dmin, near):
        r = self.r
        if dmin > 0.0:
            nx, ny = near
            fx = nx + (x - nx) * r / dmin
            fy = ny + (y - ny) * r / dmin
            ok = True
            for s in self.segs:
                if _seg_dist(s[0], s[1], s[2], s[3], fx, fy) < r - 1e-12:
                    ok = False
                    break
            if ok:
                return dmin - r
        # full search over the critical points of every capsule boundary and
        # the corners of the union's boundary
        bestsq = float("inf")
        for k, (ax, ay, bx, by, ux, uy, L) in enumerate(self.segs):
            cands = []
            if L > 0:
                t = (x - ax) * ux + (y - ay) * uy
                if -1e-12 <= t <= L + 1e-12:
                    px, py = ax + t * ux, ay + t * uy
                    cands.append((px - r * uy, py + r * ux))
                    cands.append((px + r * uy, py - r * ux))
            for ex, ey in ((ax, ay), (bx, by)):
                dd = math.hypot(x - ex, y - ey)
                if dd > 0.0:
                    cands.append((ex + (x - ex) * r / dd, ey + (y - ey) * r / dd))
            for qx, qy in cands:
                dsq = (qx - x) ** 2 + (qy - y) ** 2
                if dsq < bestsq and self._on_union_boundary(qx, qy, k):
                    bestsq = dsq
        for qx, qy in self.corners:
            dsq = (qx - x) ** 2 + (qy - y) ** 2
            if dsq < bestsq:
                bestsq = dsq
        if bestsq == float("inf"):
            return dmin - r
        return -math.sqrt(bestsq)


class Image:
    def __init__(self, path, extent):
        self.w, self.h, self.vals = read_pgm(path)
        self.e = extent
        self.half = extent / 2.0
        hh = self.half
        self.bbox = (-hh, hh, -hh, hh)

    def _uv(self, x, y):
        u = (x + self.half) * self.w / self.e - 0.5
        v = (self.half - y) * self.h / self.e - 0.5
        return u, v

    def grey(self, x, y):
        """Bilinear between pixel centres, clamped to the edge pixels; the
        caller handles 'outside the square'."""
        u, v = self._uv(x, y)
        W, H = self.w, self.h
        if u < 0.0:
            u = 0.0
        elif u > W - 1:
            u = float(W - 1)
        if v < 0.0:
            v = 0.0
        elif v > H - 1:
            v = float(H - 1)
        c0 = int(u)
        r0 = int(v)
        c1 = c0 + 1 if c0 + 1 < W else c0
        r1 = r0 + 1 if r0 + 1 < H else r0
        fu = u - c0
        fv = v - r0
        vals = self.vals
        g00 = vals[r0 * W + c0]
        g01 = vals[r0 * W + c1]
        g10 = vals[r1 * W + c0]
        g11 = vals[r1 * W + c1]
        top = g00 + (g01 - g00) * fu
        bot = g10 + (g11 - g10) * fu
        return top + (bot - top) * fv

    def m_point(self, x, y):
        if abs(x) > self.half or abs(y) > self.half:
            return 0.0
        return self.grey(x, y)

    def m_aa(self, x, y, rho):
        ax, ay = abs(x), abs(y)
        hh = self.half
        if ax <= hh - rho and ay <= hh - rho:
            return self.grey(x, y)
        # signed distance to the square's boundary
        if ax <= hh and ay <= hh:
            d = -(hh - max(ax, ay))
        else:
            d = math.hypot(max(ax - hh, 0.0), max(ay - hh, 0.0))
        frac = _disk_cdf(-d / rho)
        if frac <= 0.0:
            return 0.0
        cx = max(-hh, min(hh, x))
        cy = max(-hh, min(hh, y))
        return self.grey(cx, cy) * frac

    def const_over_disk(self, cx, cy, rb):
        hh = self.half
        if cx - rb >= hh or cx + rb <= -hh or cy - rb >= hh or cy + rb <= -hh:
            return 0.0
        if not (cx - rb >= -hh and cx + rb <= hh and cy - rb >= -hh and cy + rb <= hh):
            return None
        u_lo, v_hi = self._uv(cx - rb, cy - rb)
        u_hi, v_lo = self._uv(cx + rb, cy + rb)
        W, H = self.w, self.h
        c_lo = max(0, min(W - 1, int(math.floor(u_lo))))
        c_hi = max(0, min(W - 1, int(math.floor(u_hi)) + 1))
        r_lo = max(0, min(H - 1, int(math.floor(v_lo))))
        r_hi = max(0, min(H - 1, int(math.floor(v_hi)) + 1))
        first = self.vals[r_lo * W + c_lo]
        for r in range(r_lo, r_hi + 1):
            row = self.vals[r * W + c_lo: r * W + c_hi + 1]
            if min(row) != first or max(row) != first:
                return None
        return first


def read_pgm(path):
    with open(path, "rb") as f:
        data = f.read()
    pos = 0
    tokens = []

    def next_token():
        nonlocal pos
        n = len(data)
        while pos < n:
            ch = data[pos:pos + 1]
            if ch == b"#":
                while pos < n and data[pos:pos + 1] not in (b"\n", b"\r"):
                    pos += 1
            elif ch.isspace():
                pos += 1
            else:
                break
        start = pos
        while pos < n and not data[pos:pos + 1].isspace() and data[pos:pos + 1] != b"#":
            pos += 1
        if start == pos:
            raise EyeError("%s: truncated PGM header" % path)
        return data[start:pos]

    magic = next_token()
    if magic not in (b"P5", b"P2"):
        raise EyeError("%s: not a PGM (P5/P2) image" % path)
    w = int(next_token())
    h = int(next_token())
    maxval = int(next_token())
    if w <= 0 or h <= 0 or maxval <= 0:
        raise EyeError("%s: bad PGM size" % path)
    if magic == b"P5":
        if maxval > 255:
            raise EyeError("%s: only 8-bit P5 supported" % path)
        pos += 1  # single whitespace after maxval
        raw = data[pos:pos + w * h]
        if len(raw) != w * h:
            raise EyeError("%s: truncated PGM data" % path)
        vals = [b / maxval for b in raw]
    else:
        vals = [int(next_token()) / maxval for _ in range(w * h)]
    return w, h, vals


# ---------------------------------------------------------------------------
# eye file

class Region:
    def __init__(self, shape, geom, t0, s0, sigma, edge):
        self.shape = shape
        self.geom = geom
        self.t0 = t0
        self.s0 = s0
        self.sigma = sigma
        self.edge = edge

    def const_over_disk(self, cx, cy, rb):
        """m if it is constant over the disk of radius rb at (cx, cy), else None."""
        if self.shape == "uniform":
            return 1.0
        if self.shape == "image":
            return self.geom.const_over_disk(cx, cy, rb)
        x0, x1, y0, y1 = self.geom.bbox
        h = 0.5 * self.edge
        if cx + rb <= x0 - h or cx - rb >= x1 + h or cy + rb <= y0 - h or cy - rb >= y1 + h:
            return 0.0
        d = self.geom.sd_bound(cx, cy)
        if d >= rb + h:
            return 0.0
        if d <= -(rb + h):
            return 1.0
        return None

    def m_aa(self, x, y, rho):
        if self.shape == "image":
            return self.geom.m_aa(x, y, rho)
        e = self.edge
        h = 0.5 * e
        g = self.geom
        d = g.sd_bound(x, y)
        if d >= h + rho:
            return 0.0
        if d <= -h - rho:
            return 1.0
        if d < 0.0 and self.shape == "polyline" and g.exact:
            d = g.sd(x, y)
        return strength_aa(d, e, rho)

    def m_point(self, x, y):
        if self.shape == "uniform":
            return 1.0
        if self.shape == "image":
            return self.geom.m_point(x, y)
        return strength_point(self.geom.sd(x, y), self.edge)


def _num(v, where, key):
    if isinstance(v, bool) or not isinstance(v, (int, float)):
        raise EyeError("%s: %s must be a number" % (where, key))
    return float(v)


def _pair(v, where, key):
    if not isinstance(v, list) or len(v) != 2:
        raise EyeError("%s: %s must be [x, y]" % (where, key))
    return (_num(v[0], where, key), _num(v[1], where, key))


SHAPE_KEYS = {
    "ellipse": ({"center_mm", "radii_mm"}, {"angle_deg", "edge_mm"}),
    "ring": ({"center_mm", "inner_radius_mm", "outer_radius_mm"}, {"edge_mm"}),
    "polyline": ({"points_mm", "width_mm"}, {"edge_mm"}),
    "polygon": ({"points_mm"}, {"edge_mm"}),
    "image": ({"file", "extent_mm"}, set()),
    "uniform": (set(), set()),
}
COMMON_KEYS = {"shape", "transmission", "scatter", "scatter_sigma_deg"}


def load_eye(path, polyline_exact=True):
    with open(path, "rb") as f:
        doc = tomllib.load(f)
    base = os.path.dirname(os.path.abspath(path))
    for k in doc:
        if k not in ("name", "optics", "opacity", "observer"):
            raise EyeError("%s: unknown key %s" % (path, k))
    optics = doc.get("optics", {})
    for k in optics:
        if k not in ("pupil_radius_mm", "cornea_to_lens_mm", "axial_length_mm"):
            raise EyeError("%s: unknown key optics.%s" % (path, k))
    if "pupil_radius_mm" not in optics:
        raise EyeError("%s: optics.pupil_radius_mm missing" % path)
    pupil = _num(optics["pupil_radius_mm"], path, "pupil_radius_mm")
    if not 0.5 <= pupil <= 4.5:
        raise EyeError("%s: pupil_radius_mm out of 0.5 .. 4.5" % path)
    c = _num(optics.get("cornea_to_lens_mm", DEFAULT_C), path, "cornea_to_lens_mm")
    fe = _num(optics.get("axial_length_mm", DEFAULT_FE), path, "axial_length_mm")
    if fe <= 0 or c < 0 or c >= fe:
        raise EyeError("%s: bad cornea_to_lens_mm / axial_length_mm" % path)
    regions = []
    for idx, reg in enumerate(doc.get("opacity", [])):
        where = "%s: opacity[%d]" % (path, idx)
        shape = reg.get("shape")
        if shape not in SHAPE_KEYS:
            raise EyeError("%s: unknown shape %r" % (where, shape))
        req, opt = SHAPE_KEYS[shape]
        for k in reg:
            if k not in req and k not in opt and k not in COMMON_KEYS:
                raise EyeError("%s: unknown key %s for shape %s" % (where, k, shape))
        for k in req | {"transmission", "scatter", "scatter_sigma_deg"}:
            if k not in reg:
                raise EyeError("%s: missing key %s" % (where, k))
        t0 = _num(reg["transmission"], where, "transmission")
        s0 = _num(reg["scatter"], where, "scatter")
        sg = _num(reg["scatter_sigma_deg"], where, "scatter_sigma_deg")
        if not (0 <= t0 <= 1 and 0 <= s0 <= 1 and t0 + s0 <= 1 + 1e-12):
            raise EyeError("%s: transmission/scatter out of range or t0 + s0 > 1" % where)
        if sg < 0:
            raise EyeError("%s: scatter_sigma_deg < 0" % where)
        edge = _num(reg.get("edge_mm", DEFAULT_EDGE), where, "edge_mm")
        if edge < 0:
            raise EyeError("%s: edge_mm < 0" % where)
        if shape == "ellipse":
            radii = _pair(reg["radii_mm"], where, "radii_mm")
            if min(radii) <= 0:
                raise EyeError("%s: radii_mm must be > 0" % where)
            geom = Ellipse(_pair(reg["center_mm"], where, "center_mm"), radii,
                           _num(reg.get("angle_deg", 0.0), where, "angle_deg"))
        elif shape == "ring":
            r1 = _num(reg["inner_radius_mm"], where, "inner_radius_mm")
            r2 = _num(reg["outer_radius_mm"], where, "outer_radius_mm")
            if not 0 <= r1 < r2:
                raise EyeError("%s: need 0 <= inner_radius_mm < outer_radius_mm" % where)
            geom = Ring(_pair(reg["center_mm"], where, "center_mm"), r1, r2)
        elif shape == "polyline":
            pts = [_pair(p, where, "points_mm") for p in reg["points_mm"]]
            if len(pts) < 2:
                raise EyeError("%s: polyline needs >= 2 points" % where)
            w = _num(reg["width_mm"], where, "width_mm")
            if w <= 0:
                raise EyeError("%s: width_mm must be > 0" % where)
            geom = Polyline(pts, w, exact=polyline_exact)
        elif shape == "polygon":
            pts = [_pair(p, where, "points_mm") for p in reg["points_mm"]]
            if len(pts) < 3:
                raise EyeError("%s: polygon needs >= 3 points" % where)
            geom = Polygon(pts)
        elif shape == "image":
            fn = reg["file"]
            if not isinstance(fn, str):
                raise EyeError("%s: file must be a string" % where)
            ext = _num(reg["extent_mm"], where, "extent_mm")
            if ext <= 0:
                raise EyeError("%s: extent_mm must be > 0" % where)
            ipath = os.path.join(base, fn)
            if not os.path.isfile(ipath):
                raise EyeError("%s: image %s missing" % (where, ipath))
            geom = Image(ipath, ext)
        else:
            geom = None
        regions.append(Region(shape, geom, t0, s0, sg, edge))
    observer = doc.get("observer", {})
    for k in observer:
        if k not in OBSERVER_KEYS:
            raise EyeError("%s: unknown key observer.%s" % (path, k))
    c0 = _num(observer.get("contrast_threshold", DEFAULT_C0), path, "contrast_threshold")
    return {
        "name": str(doc.get("name", "")),
        "pupil": pupil, "c": c, "fe": fe,
        "regions": regions, "c0": c0,
    }


# ---------------------------------------------------------------------------
# quadrature and footprint means

def make_quad(rb, rings):
    """Exact tiling of the disk of radius rb: a centre disk of radius dr and
    rings of width dr cut into ~square sectors.  (dx, dy, weight, rho) per
    sub-cell, sample at the sector's centroid, rho = radius of a disk of equal
    area (used for anti-aliasing)."""
    dr = rb / rings
    quad = [(0.0, 0.0, math.pi * dr * dr, dr)]
    golden = math.pi * (3.0 - math.sqrt(5.0))
    for k in range(1, rings):
        r1 = k * dr
        r2 = (k + 1) * dr
        n = max(3, int(round(2.0 * math.pi * (k + 0.5))))
        dth = 2.0 * math.pi / n
        area = 0.5 * dth * (r2 * r2 - r1 * r1)
        rc = (2.0 / 3.0) * (r2 ** 3 - r1 ** 3) / (r2 * r2 - r1 * r1) * \
            math.sin(dth / 2.0) / (dth / 2.0)
        rho = math.sqrt(area / math.pi)
        off = golden * k
        for i in range(n):
            th = off + (i + 0.5) * dth
            quad.append((rc * math.cos(th), rc * math.sin(th), area, rho))
    total = sum(q[2] for q in quad)
    return [(dx, dy, w / total, rho) for dx, dy, w, rho in quad]


def _fold(regs_m):
    """(t, s, s*sigma^2) at a point from [(region, m), ...]."""
    t = 1.0
    u = 1.0
    ws = 0.0
    wss = 0.0
    for reg, m in regs_m:
        tk = 1.0 - m * (1.0 - reg.t0)
        sk = m * reg.s0
        t *= tk
        u *= tk + sk
        if sk > 0.0:
            w = sk / (tk + sk)
            ws += w
            wss += w * reg.sigma * reg.sigma
    s = u - t
    if s < 0.0:
        s = 0.0
    sig2 = wss / ws if ws > 0.0 else 0.0
    return t, s, s * sig2


def footprint_means(regions, cx, cy, rb, quad):
    consts = []
    mixed = []
    for reg in regions:
        m = reg.const_over_disk(cx, cy, rb)
        if m is None:
            mixed.append(reg)
        elif m > 0.0:
            consts.append((reg, m))
    if not mixed:
        return _fold(consts)
    # constant part of the products
    tc = 1.0
    uc = 1.0
    wsc = 0.0
    wssc = 0.0
    for reg, m in consts:
        tk = 1.0 - m * (1.0 - reg.t0)
        sk = m * reg.s0
        tc *= tk
        uc *= tk + sk
        if sk > 0.0:
            w = sk / (tk + sk)
            wsc += w
            wssc += w * reg.sigma * reg.sigma
    mix = [(reg, 1.0 - reg.t0, reg.s0, reg.sigma * reg.sigma) for reg in mixed]
    T = 0.0
    S = 0.0
    SS = 0.0
    for dx, dy, wq, rho in quad:
        x = cx + dx
        y = cy + dy
        t = tc
        u = uc
        ws = wsc
        wss = wssc
        for reg, a0, s0, sg2 in mix:
            m = reg.m_aa(x, y, rho)
            if m > 0.0:
                tk = 1.0 - m * a0
                sk = m * s0
                t *= tk
                u *= tk + sk
                if sk > 0.0:
                    w = sk / (tk + sk)
                    ws += w
                    wss += w * sg2
        s = u - t
        if s > 0.0:
            S += wq * s
            if ws > 0.0:
                SS += wq * s * wss / ws
        T += wq * t
    return T, S, SS


def brute_means(regions, cx, cy, rb, n):
    """Plain point sampling on an n x n grid over the disk (for --selftest)."""
    T = S = SS = 0.0
    cnt = 0
    h = 2.0 * rb / n
    for i in range(n):
        x = -rb + (i + 0.5) * h
        for j in range(n):
            y = -rb + (j + 0.5) * h
            if x * x + y * y > rb * rb:
                continue
            t, s, ss = _fold([(reg, reg.m_point(cx + x, cy + y)) for reg in regions])
            T += t
            S += s
            SS += ss
            cnt += 1
    return T / cnt, S / cnt, SS / cnt


def derived(T, S, SS, c0):
    sigma = math.sqrt(SS / S) if S > 0.0 else 0.0
    kappa = 1.0 - math.exp(-R_F * R_F / (2.0 * sigma * sigma)) if sigma > 0.0 else 0.0
    a = 1.0 - (T + S * kappa)
    if T + S > 0.0:
        beta = S / (T + S)
    else:
        beta = None
    if beta is None or beta >= 1.0:
        contrast = 1.0
    else:
        contrast = min(1.0, c0 / (1.0 - beta))
    return a, beta, sigma, contrast


DEFAULT_RINGS = {"dual_lcd": 16, "dlp_mask": 10, "phone": 10}


def truth_maps(eye, prototype, rings=None, raw=None):
    """The truth maps document.  If raw is a dict, it is filled with
    (x_mm, y_mm) -> (T, S, <s sigma^2>) per cell."""
    pitch, rb = prototype_geometry(prototype)
    quad = make_quad(rb, rings or DEFAULT_RINGS[prototype])
    scale = (1.0 - eye["c"] / eye["fe"]) / (1.0 - DEFAULT_C / DEFAULT_FE)
    R = eye["pupil"]
    real_pitch = pitch * scale
    nmax = int(math.ceil(R / real_pitch)) + 1
    cells = []
    opaque = []
    for j in range(nmax, -nmax - 1, -1):
        for i in range(-nmax, nmax + 1):
            x = i * pitch
            y = j * pitch
            rx = x * scale
            ry = y * scale
            if math.sqrt(rx * rx + ry * ry) > R:
                continue
            T, S, SS = footprint_means(eye["regions"], rx, ry, rb, quad)
            a, beta, sigma, contrast = derived(T, S, SS, eye["c0"])
            if raw is not None:
                raw[(x, y)] = (T, S, SS)
            op = 1 if a >= OPACITY_CRITERION else 0
            cell = {"x_mm": x, "y_mm": y, "p_opaque": op,
                    "attenuation": {"mean": a, "sd": 0}}
            if beta is not None:
                cell["psf_beta"] = {"mean": beta, "sd": 0}
            cell["psf_sigma_deg"] = {"mean": sigma, "sd": 0}
            cell["contrast_threshold"] = {"mean": contrast, "sd": 0}
            cells.append(cell)
            if op:
                opaque.append((x, y))
    area = len(opaque) * pitch * pitch
    centroid = None
    if opaque:
        centroid = [sum(p[0] for p in opaque) / len(opaque),
                    sum(p[1] for p in opaque) / len(opaque)]
    return {
        "schema": "catra.maps/1", "prototype": prototype, "strategy": "truth",
        "seed": 0, "eye": eye["name"], "opacity_criterion": OPACITY_CRITERION,
        "pupil_radius_mm": {"mean": R, "sd": 0},
        "grid": {"pitch_mm": pitch, "beam_radius_mm": rb},
        "cells": cells,
        "summary": {"opacity_area_mm2": area, "opacity_centroid_mm": centroid,
                    "cataract_present": {"p": 1 if area > 0 else 0, "decision": area > 0},
                    "warnings": []},
    }


def write_json(doc, out):
    tmp = out + ".tmp"
    with open(tmp, "w") as f:
        json.dump(doc, f, indent=1)
        f.write("\n")
    os.replace(tmp, out)


def selftest(seed, count, ncells):
    """Compare the quadrature against brute-force point sampling on random
    eyes, at cells close to region boundaries."""
    import random
    import tempfile
    sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
    import random_eyes
    rng = random.Random(seed)
    worst = 0.0
    with tempfile.TemporaryDirectory() as d:
        paths = random_eyes.generate(seed, count, d)
        for p in paths:
            eye = load_eye(p)
            for proto in ("phone", "dual_lcd", "dlp_mask"):
                pitch, rb = prototype_geometry(proto)
                quad = make_quad(rb, DEFAULT_RINGS[proto])
                tried = 0
                errs = []
                while len(errs) < ncells and tried < 4000:
                    tried += 1
                    R = eye["pupil"]
                    cx = rng.uniform(-R, R)
                    cy = rng.uniform(-R, R)
                    if not any(reg.const_over_disk(cx, cy, rb) is None for reg in eye["regions"]):
                        continue
                    q = footprint_means(eye["regions"], cx, cy, rb, quad)
                    b = brute_means(eye["regions"], cx, cy, rb, 600)
                    aq = derived(*q, eye["c0"])[0]
                    ab = derived(*b, eye["c0"])[0]
                    e = max(abs(q[0] - b[0]), abs(q[1] - b[1]), abs(aq - ab))
                    errs.append(e)
                if errs:
                    worst = max(worst, max(errs))
                    print("%s %-8s cells=%d max|dT,dS,da|=%.5f mean=%.5f" % (
                        eye["name"], proto, len(errs), max(errs), sum(errs) / len(errs)))
    print("worst %.5f" % worst)
    return 0


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--eye")
    ap.add_argument("--prototype", choices=sorted(PROTOTYPES))
    ap.add_argument("--out")
    ap.add_argument("--rings", type=int, default=None,
                    help="quadrature rings across the beam radius (default per prototype)")
    ap.add_argument("--polyline-distance", choices=("exact", "approx"), default="exact",
                    help="inside a polyline: exact distance to the union's boundary "
                         "(default) or width/2 - distance to the polyline")
    ap.add_argument("--selftest", action="store_true",
                    help="check the quadrature against brute force on random eyes")
    ap.add_argument("--seed", type=int, default=1)
    args = ap.parse_args(argv)
    if args.selftest:
        return selftest(args.seed, 6, 4)
    if not (args.eye and args.prototype and args.out):
        ap.error("--eye, --prototype and --out are required")
    try:
        eye = load_eye(args.eye, polyline_exact=(args.polyline_distance == "exact"))
    except (EyeError, OSError, tomllib.TOMLDecodeError) as exc:
        print("truth_reference.py: %s" % exc, file=sys.stderr)
        return 2
    write_json(truth_maps(eye, args.prototype, args.rings), args.out)
    return 0


if __name__ == "__main__":
    sys.exit(main())
