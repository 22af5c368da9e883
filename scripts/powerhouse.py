#!/usr/bin/env python3
"""Generates examples/powerhouse.fault: a synthetic fault network of the
underground powerhouse area of the Huizhou pumped-storage hydroplant, after
the NURBS fault-network paper (section 5:
"the trial heading exposes 67 faults in the powerhouse area ... five groups,
NW, NNW, NE, NNE and nearly EW ... NW, NNW or NE in majority").

    python3 scripts/powerhouse.py > examples/powerhouse.fault

Python 3 standard library only; deterministic (fixed SEED, no clock, no hash
order), so rerunning it reproduces the file byte for byte (it takes about a
minute). Its output is already in `faultline fmt`'s canonical layout. If a
change makes a fault impossible to place, it stops with a count of the reasons
candidates were dropped.

What it models (fictional but plausible, not survey data):
  * A 480 x 360 x 400 m block of granite in a local grid (x east, y north,
    z elevation, metres) around the two caverns (see EXCAVATIONS).
  * 67 steep faults (dips 60-88 degrees) in five strike groups:
      NE  (N42-60E, dipping SE)     16 faults, oldest set
      NW  (N40-60W, dipping SW)     17 faults  } one generation, the second set
      NNW (N12-25W, dipping WSW)    15 faults  }
      EW  (N80E-S80E, dipping S)     9 faults, third set
      NNE (N12-28E, dipping ESE)    10 faults, youngest set
    A few faults dip the other way (antithetic: a quarter of the candidates
    do, but most of those would meet a fault of their own set at depth and are
    dropped), and two NW faults are late reactivations, younger than every
    other set.
  * Sizes: six master faults cross the whole block (thickness 2-3 m), 18
    medium faults are 150-300 m long, the rest are short (60-200 m) faults of
    limited height, 0.3-1 m thick; four are bare slip surfaces (thickness 0).
  * Each fault's mid-surface is its horizontal trace at ZREF moved down the
    dip line of the fault's centre: a plane for most faults; for the master
    faults and about one in five of the others (P_CURVED) a gently curved trace
    (a little bend and S-shape), which makes the surface a cylinder along
    that dip line. Every row of picks on a curved fault has the same extent,
    so its rows are translates of one another and the NURBS surface through
    them is exactly such a cylinder too (a curved candidate whose rows would
    end at different places, e.g. on a fault it abuts, is made planar). It
    is written as a 4 x 5 (masters 4 x 7) grid of picks on that surface
    (`through`; rows are horizontal, at four elevations), or for about one
    fault in seven as a cubic control net that interpolates the same picks at
    the Greville abscissae of the default clamped uniform knots (`control`).
  * Ages: every fault has a relative age (its set's, plus a random rank within
    it). Faults are placed one by one; where a new fault would run into an
    existing one, it either stops short of it, ends on it with a small
    overshoot (the younger of the two abutting the older), or crosses it far
    enough that both sides of the older one are substantial. A candidate is
    kept only if its intersection with every other fault is unambiguous at every
    elevation in the block (checked every 20 m): no contact (with a clearance),
    a clean cut (the younger fault's extent covers the older one's wherever they
    meet and both extend at least 12 m past the intersection), or a clean abut.
    Faults of one set never touch and keep at least 15 m apart, and faults
    that do not touch inside the block do not cross just outside it either
    (their zones would meet inside it).
  * Relations follow from that: `Y cuts X` for every clean crossing, `Y abuts X`
    for every ending, with Y the younger fault, so the precedence graph is
    acyclic by construction. A few `after` relations give ages between faults
    that come near each other without touching. Slips are mostly normal
    dip-slip (some reverse, some oblique on planar faults), a small fault-level
    slip within the zone's thickness, and per relation `large slip` of a few
    metres on master and medium faults. A slip is along the dip line of the
    younger fault's centre (turned toward the strike by the rake on an oblique
    one), which lies in the whole surface (planar or a cylinder along it), so
    it is in the plane of the cutting fault wherever the faults meet.
    Block kinematics (issue 12): each cutting fault keeps one slip (the one
    most of its cuts use) and one mode: if any of its cuts is `large` (an
    unmarked cut is `large` when |slip| exceeds the fault's thickness), all
    of them are. Its block then moves rigidly everywhere, the faults it
    cuts and those it does not alike; a `small` cut beside it dragged its
    fault while the fault ending on it moved as a block, and their junction
    opened near it (8 of the 20 cutting faults mixed the two: 4 of the 6
    W0706 and 17 of the 33 W0720 of the build, 5 of part-overlaps' 13 pairs).
  * Resolution: masters are sampled 30 x 80 (u down dip, v along strike),
    the others at the model's 30 x 40, except three curved masters whose
    mesh chords sagged by more than the tolerance off their NURBS surfaces
    where younger faults end on them, so that the younger parts, cut on the
    exact surface, poked through the chords (W0720 f107/f136, f108/f136 and
    f147/f133; and f126/f131, f125/f133 below the tolerance x contact area
    but above part-overlaps' share): f136 and f126 get 30 x 160 (11.4 m
    chords along strike sagged 1.6 mm), f133 80 x 160 (its overlap with f147
    needs the finer rows too: at 30 x 160 it stays). About 1 s more build.
  * The checks use the analytic surfaces; the NURBS surfaces faultline builds
    through the picks follow them to within about 0.3 m between picks, well
    inside the margins above. Picks and slips are written with four decimals,
    so that each slip lies in the NURBS surface of its fault to far less than
    the model's tolerance (0.001 m): faultline warns (W0703) otherwise.
  * The block is larger than the paper example's 400 x 300 m: at that size the
    67 faults could not all be placed under these rules.
  * Names f101..f167 follow the order in which the faults are met going east
    at elevation 190 m (the order a trial heading along the block would number
    them in).
"""

import math
import random
import sys

SEED = 2
XMAX, YMAX, ZMAX = 480.0, 360.0, 400.0
ZREF = 190.0  # reference elevation of the fault frames
FULL_ROWS = (-20.0, 120.0, 280.0, 420.0)  # row elevations of faults crossing the block
LEVEL_STEP = 20.0  # elevations at which intersections are checked
CUT_MARGIN = 12.0  # both faults extend at least this far past an intersection
P_CURVED = {"A": 1.0, "B": 0.6, "C": 0.4}  # share of faults with curved traces
SAME_GROUP_GAP = 15.0  # faults of one set keep at least this far apart
CLEARANCE = 8.0  # faults that do not touch keep at least this far apart
# Samples of the master faults (u across the rows, down dip; v along strike):
# 30 x 80 leaves the chords of three curved masters sagging by up to 1.6 mm
# off their NURBS surfaces where younger faults end on them (W0720 with the
# sag help of docs/validity.md), so those get what removes their overlaps.
MASTER_RESOLUTION = {"f126": "30 x 160", "f133": "80 x 160", "f136": "30 x 160"}

# name, strike azimuth range (deg, of the strike vector s), dip sense along
# m = s rotated 90 deg clockwise, dip range, colour, age of the set, counts of
# master / medium / short faults.
GROUPS = [
    ("NE", (42.0, 60.0), +1, (64.0, 82.0), "#d62728", 1, (2, 4, 10)),
    ("NW", (120.0, 140.0), +1, (68.0, 85.0), "#1f77b4", 2, (1, 5, 11)),
    ("NNW", (155.0, 168.0), +1, (72.0, 88.0), "#2ca02c", 2, (1, 4, 10)),
    ("EW", (80.0, 100.0), +1, (74.0, 88.0), "#9467bd", 3, (1, 2, 6)),
    ("NNE", (12.0, 28.0), +1, (70.0, 86.0), "#ff7f0e", 4, (1, 3, 6)),
]
GROUP_TEXT = {
    "NE": "NE group (strike N42-60E, dipping SE; the oldest set)",
    "NW": "NW group (strike N40-60W, dipping SW; with the NNW set, the second)",
    "NNW": "NNW group (strike N12-25W, dipping WSW; with the NW set, the second)",
    "EW": "nearly EW group (strike N80E-S80E, dipping S; the third set)",
    "NNE": "NNE group (strike N12-28E, dipping ESE; the youngest set)",
}


# ---------------------------------------------------------------- numbers


def num(v, places=1):
    """A number literal: rounded, without a trailing .0, never -0."""
    r = round(v, places)
    if r == 0:
        r = 0.0
    if r == int(r):
        return str(int(r))
    return ("%.*f" % (places, r)).rstrip("0")


def lagrange(zs, vs, z):
    total = 0.0
    for i, zi in enumerate(zs):
        w = 1.0
        for j, zj in enumerate(zs):
            if j != i:
                w *= (z - zj) / (zi - zj)
        total += w * vs[i]
    return total


def inside(p, pad=0.0):
    return -pad <= p[0] <= XMAX + pad and -pad <= p[1] <= YMAX + pad


# ---------------------------------------------------------------- faults


class Fault:
    """A fault's analytic mid-surface and its extent.

    In the frame of the fault (origin O at elevation ZREF, strike s, horizontal
    normal m), the trace at elevation z is the curve a -> O + a s + off(a, z) m
    for a in [A0(z), A1(z)]; A0 and A1 interpolate the extents of the four rows.
    """

    def __init__(self, group, cls, rng):
        self.group = group[0]
        self.cls = cls
        self.color_base = group[4]
        self.gen = group[5]
        self.name = None
        self.rng = rng
        self.control = False

    def setup(self, origin, strike, sigma, dip, q, b2, b3, g, rows):
        self.ox, self.oy = origin
        self.strike = strike
        t = math.radians(strike)
        self.sx, self.sy = math.sin(t), math.cos(t)
        self.mx, self.my = math.cos(t), -math.sin(t)
        self.sigma = sigma
        self.dip = dip
        self.c0 = 1.0 / math.tan(math.radians(dip))
        self.q = q
        self.b2, self.b3, self.g = b2, b3, g
        self.rows = list(rows)
        self.zlo, self.zhi = rows[0], rows[-1]
        self._ext = {}

    # -- analytic surface
    def off(self, a, z):
        depth = self.sigma * ((ZREF - z) * self.c0 + self.q * (z - ZREF) ** 2)
        bend = (self.b2 * a * a / 2 + self.b3 * a ** 3 / 6) * (1 + self.g * (z - ZREF) / 300)
        return depth + bend

    def doff_da(self, a, z):
        return (self.b2 * a + self.b3 * a * a / 2) * (1 + self.g * (z - ZREF) / 300)

    def doff_dz(self, a, z):
        depth = self.sigma * (-self.c0 + 2 * self.q * (z - ZREF))
        bend = (self.b2 * a * a / 2 + self.b3 * a ** 3 / 6) * (self.g / 300)
        return depth + bend

    def plan(self, a, z, off=None):
        o = self.off(a, z) if off is None else off
        return (self.ox + a * self.sx + o * self.mx, self.oy + a * self.sy + o * self.my)

    def point3(self, a, z):
        x, y = self.plan(a, z)
        return (x, y, z)

    # -- extent
    def set_extent(self, a0s, a1s):
        self.a0s, self.a1s = list(a0s), list(a1s)
        self._ext = {}

    def exists(self, z):
        return self.zlo - 1e-9 <= z <= self.zhi + 1e-9

    def ext(self, z):
        e = self._ext.get(z)
        if e is None:
            e = (lagrange(self.rows, self.a0s, z), lagrange(self.rows, self.a1s, z))
            self._ext[z] = e
        return e

    def off_ext(self, a, z):
        """off, continued along its tangent beyond the extent at z."""
        a0, a1 = self.ext(z)
        if a < a0:
            return self.off(a0, z) + self.doff_da(a0, z) * (a - a0)
        if a > a1:
            return self.off(a1, z) + self.doff_da(a1, z) * (a - a1)
        return self.off(a, z)

    def plan_ext(self, a, z):
        return self.plan(a, z, self.off_ext(a, z))

    def local(self, p, z):
        """(a, h): strike coordinate of p and its offset from the (continued) trace."""
        dx, dy = p[0] - self.ox, p[1] - self.oy
        a = dx * self.sx + dy * self.sy
        return a, dx * self.mx + dy * self.my - self.off_ext(a, z)

    def tips(self, z):
        a0, a1 = self.ext(z)
        return self.plan(a0, z), self.plan(a1, z)

    def dist(self, p, z):
        """Plan distance from p to the trace at z (approximate, for near-straight traces)."""
        a, h = self.local(p, z)
        a0, a1 = self.ext(z)
        if a0 <= a <= a1:
            return abs(h)
        t = self.plan(a0 if a < a0 else a1, z)
        return math.hypot(p[0] - t[0], p[1] - t[1])

    def bbox(self, z, pad):
        a0, a1 = self.ext(z)
        pts = [self.plan(a0 + (a1 - a0) * k / 4, z) for k in range(5)]
        xs = [p[0] for p in pts]
        ys = [p[1] for p in pts]
        return (min(xs) - pad, min(ys) - pad, max(xs) + pad, max(ys) + pad)

    def tangent(self, a, z):
        d = self.doff_da(a, z)
        tx, ty = self.sx + d * self.mx, self.sy + d * self.my
        n = math.hypot(tx, ty)
        return tx / n, ty / n

    def normal3(self, a, z):
        """Unit normal of the mid-surface at (a, z), with z >= 0."""
        da, dz = self.doff_da(a, z), self.doff_dz(a, z)
        ta = (self.sx + da * self.mx, self.sy + da * self.my, 0.0)
        tz = (dz * self.mx, dz * self.my, 1.0)
        n = cross(ta, tz)
        ln = math.sqrt(dot(n, n))
        n = tuple(c / ln for c in n)
        return n if n[2] >= 0 else tuple(-c for c in n)

    def slip_at(self, a, z, mag, sense, rake):
        """A slip of length mag in the tangent plane at (a, z): the hanging
        wall down the dip (normal), up it (reverse), turned by rake toward strike."""
        n = self.normal3(a, z)
        down = (n[0] * n[2], n[1] * n[2], n[2] * n[2] - 1.0)  # -ez projected on the plane
        ld = math.sqrt(dot(down, down))
        down = tuple(c / ld for c in down)
        along = cross(n, down)
        r = math.radians(rake)
        v = tuple(sense * (math.cos(r) * down[i]) + math.sin(r) * along[i] for i in range(3))
        return tuple(mag * c for c in v)

    def visible_length(self, z):
        if not self.exists(z):
            return 0.0
        a0, a1 = self.ext(z)
        n = 40
        total = 0.0
        prev = None
        for k in range(n + 1):
            p = self.plan(a0 + (a1 - a0) * k / n, z)
            if prev is not None and inside(p) and inside(prev):
                total += math.hypot(p[0] - prev[0], p[1] - prev[1])
            prev = p
        return total


def dot(a, b):
    return sum(x * y for x, y in zip(a, b))


def cross(a, b):
    return (a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0])


def levels(lo, hi):
    lo, hi = max(lo, 0.0), min(hi, ZMAX)
    if lo > hi:
        return []
    out = [lo]
    z = math.floor(lo / LEVEL_STEP + 1) * LEVEL_STEP
    while z < hi - 1e-6:
        out.append(z)
        z += LEVEL_STEP
    if hi > lo:
        out.append(hi)
    return out


# ---------------------------------------------------------------- intersections


def roots_along(y, x, z, a_lo, a_hi, n=16, extended=True):
    """Strike coordinates on y's trace (continued if extended) where it meets x's."""
    def g(a):
        p = y.plan_ext(a, z) if extended else y.plan(a, z)
        return x.local(p, z)[1]

    out = []
    step = (a_hi - a_lo) / n
    pa, pg = a_lo, g(a_lo)
    for k in range(1, n + 1):
        ca = a_lo + step * k
        cg = g(ca)
        if pg == 0.0:
            out.append(pa)
        elif (pg < 0) != (cg < 0):
            lo, hi, glo = pa, ca, pg
            for _ in range(40):
                mid = 0.5 * (lo + hi)
                gm = g(mid)
                if (gm < 0) == (glo < 0):
                    lo, glo = mid, gm
                else:
                    hi = mid
            out.append(0.5 * (lo + hi))
        pa, pg = ca, cg
    return out


def level_info(y, x, z):
    """How the traces of y and x meet at elevation z."""
    ey, ex = y.ext(z), x.ext(z)
    crossings = []
    for a in roots_along(y, x, z, ey[0] - 300, ey[1] + 300):
        p = y.plan_ext(a, z)
        ax = x.local(p, z)[0]
        actual = ey[0] <= a <= ey[1] and ex[0] <= ax <= ex[1]
        crossings.append((a, ax, p, actual, inside(p)))
    return crossings


REJECT = "reject"


def angle_sin(y, x, ay, ax, z):
    ty, tx = y.tangent(ay, z), x.tangent(ax, z)
    return abs(ty[0] * tx[1] - ty[1] * tx[0])


def verdict(y, x):
    """The relation of y (younger) and x, from their geometry: None (no
    contact), "cuts", "abuts" or REJECT (ambiguous), with the cross levels."""
    zs = levels(max(y.zlo, x.zlo), min(y.zhi, x.zhi))
    if not zs:
        return None, []
    # quick test: far apart at every level
    near = False
    for z in zs:
        by, bx = y.bbox(z, 30.0), x.bbox(z, 30.0)
        if by[0] <= bx[2] and bx[0] <= by[2] and by[1] <= bx[3] and bx[1] <= by[3]:
            near = True
            break
    if not near:
        return None, []
    same = y.group == x.group
    info = []
    any_cross = False
    edge = False
    for z in zs:
        cr = level_info(y, x, z)
        inb = [c for c in cr if c[4]]
        act = [c for c in inb if c[3]]
        if len(act) > 1:
            stat("v: double")
            return REJECT, []
        if act:
            any_cross = True
        # crossing just outside the block: the zones would touch inside it
        pad = CLEARANCE + (y.thick + x.thick) / 2
        if any(c[3] and not c[4] and inside(c[2], pad) for c in cr):
            edge = True
        info.append((z, inb, act))
    if not any_cross and edge:
        stat("v: crossing at the edge")
        return REJECT, []
    if not any_cross:
        # no contact: keep a clearance between the traces in the block
        for z, inb, act in info:
            sin_a = 1.0
            if inb:
                c = inb[0]
                sin_a = angle_sin(y, x, c[0], c[1], z)
            gap = CLEARANCE + (y.thick + x.thick) / 2
            if same:
                gap = SAME_GROUP_GAP + (y.thick + x.thick) / 2
            elif sin_a < 0.5:
                gap += 8.0
            for f, o in ((y, x), (x, y)):
                for t in f.tips(z):
                    if inside(t) and o.dist(t, z) < gap:
                        stat("v: clearance")
                        return REJECT, []
            if same:
                # near-parallel traces: also sample their interiors
                a0, a1 = y.ext(z)
                for k in range(1, 8):
                    p = y.plan(a0 + (a1 - a0) * k / 8, z)
                    if inside(p) and x.dist(p, z) < gap:
                        stat("v: parallel")
                        return REJECT, []
        return None, []
    if same:
        stat("v: same crossing")
        return REJECT, []
    cross_levels = [(z, act[0]) for z, inb, act in info if act]
    # an intersection that only grazes the block (a corner, an edge) is ambiguous
    if sum(1 for z, c in cross_levels if inside(c[2], -5.0)) < 2:
        stat("v: grazing")
        return REJECT, []
    # y cuts x: y covers x wherever x is in the block, and at every level the
    # traces cross cleanly, or their crossing is outside the block
    ok_cut = y.zlo <= max(x.zlo, 0.0) + 0.5 and y.zhi >= min(x.zhi, ZMAX) - 0.5
    why = "cut: height" if not ok_cut else ""
    if ok_cut:
        for z, inb, act in info:
            if not inb:
                continue
            if len(inb) > 1 or not act:
                ok_cut = False
                why = "cut: not at every level"
                break
            for f, o in ((y, x), (x, y)):
                for t in f.tips(z):
                    if inside(t) and abs(o.local(t, z)[1]) < CUT_MARGIN + o.thick / 2:
                        ok_cut = False
                        why = "cut: margin"
            if not ok_cut:
                break
    if ok_cut:
        return "cuts", cross_levels
    # y abuts x: x covers y, and at every level y ends just past x
    ok_abut = x.zlo <= max(y.zlo, 0.0) + 0.5 and x.zhi >= min(y.zhi, ZMAX) - 0.5
    side = None
    if ok_abut:
        for z, inb, act in info:
            if not inb:
                continue
            if len(inb) > 1 or not act:
                ok_abut = False
                break
            for t in x.tips(z):
                if inside(t) and abs(y.local(t, z)[1]) < CUT_MARGIN + y.thick / 2:
                    ok_abut = False
            t0, t1 = y.tips(z)
            h0, h1 = abs(x.local(t0, z)[1]), abs(x.local(t1, z)[1])
            s = 0 if h0 < h1 else 1
            short, other = (h0, h1) if s == 0 else (h1, h0)
            if side is None:
                side = s
            if s != side or not (x.thick / 2 + 0.3 <= short <= x.thick / 2 + 12.0):
                ok_abut = False
            if other < 30.0:
                ok_abut = False
            if not ok_abut:
                break
    if ok_abut:
        return "abuts", cross_levels
    stat("v: partial (%s)" % why)
    return REJECT, []


# ---------------------------------------------------------------- placement


def cross_on(z_fault, x, z, a_from, a_to):
    """First point of z_fault's analytic trace in [a_from, a_to] (in that order)
    where it meets x's actual trace at z: (a, sin of the angle) or None."""
    if not x.exists(z):
        return None
    lo, hi = min(a_from, a_to), max(a_from, a_to)
    best = None
    ex = x.ext(z)
    for a in roots_along(z_fault, x, z, lo, hi, n=12, extended=False):
        p = z_fault.plan(a, z)
        ax = x.local(p, z)[0]
        if ex[0] <= ax <= ex[1]:
            if best is None or abs(a - a_from) < abs(best[0] - a_from):
                best = (a, angle_sin(z_fault, x, a, ax, z))
    return best


def cross_near(z_fault, x, z, a_ref, reach):
    """Where z_fault's analytic trace meets x's actual trace at z, nearest to
    a_ref: (a, sin of the angle) or None."""
    if not x.exists(z):
        return None
    best = None
    ex = x.ext(z)
    for a in roots_along(z_fault, x, z, -reach, reach, n=24, extended=False):
        p = z_fault.plan(a, z)
        ax = x.local(p, z)[0]
        if ex[0] <= ax <= ex[1] and (best is None or abs(a - a_ref) < abs(best[0] - a_ref)):
            best = (a, angle_sin(z_fault, x, a, ax, z))
    return best


def plan_ends(f, placed, nominal, rng):
    """Extents of f's rows: nominal ends, shortened or lengthened where f runs
    into placed faults. Returns (a0s, a1s) or None."""
    if f.cls == "A":
        return [-n for n in nominal[-1]], list(nominal[+1])
    zc = min(max((f.zlo + f.zhi) / 2, 0.0), ZMAX)
    ends = {}
    for side in (-1, +1):
        nom = [side * n for n in nominal[side]]
        reach = max(abs(v) for v in nom) + 25.0
        # obstacles at the reference elevation, nearest first
        obst = []
        for x in placed:
            c = cross_on(f, x, zc, 0.0, side * reach)
            if c is not None and inside(f.plan(c[0], zc), 5.0):
                obst.append((abs(c[0]), x))
        obst.sort(key=lambda o: o[0])
        end = list(nom)
        for a_ref, x in obst:
            a_ref *= side
            younger_f = f.age > x.age
            f_covers_x = f.zlo <= max(x.zlo, 0) + 0.5 and f.zhi >= min(x.zhi, ZMAX) - 0.5
            x_covers_f = x.zlo <= max(f.zlo, 0) + 0.5 and x.zhi >= min(f.zhi, ZMAX) - 0.5
            can_cut = x.group != f.group and (f_covers_x if younger_f else x_covers_f)
            can_abut = x.group != f.group and younger_f and x_covers_f
            # where f meets x at each row (nearest to the reference crossing)
            crossings = [cross_near(f, x, z, a_ref, reach + 300) for z in f.rows]
            # ending on x needs the crossing at every row, at an angle
            can_end = all(c is not None and c[1] > 0.3 for c in crossings)
            p_abut = {"A": 0.0, "B": 0.45, "C": 0.6}[f.cls]
            if can_abut and can_end and rng.random() < p_abut:
                over = x.thick / 2 + rng.uniform(1.5, 4.0)
                end = [c[0] + side * over / c[1] for c in crossings]
                break
            if can_cut:
                extra = rng.uniform(CUT_MARGIN + 6.0, CUT_MARGIN + 30.0) + x.thick / 2
                end = [
                    e if c is None else side * max(side * e, side * c[0] + extra / max(c[1], 0.3))
                    for e, c in zip(end, crossings)
                ]
                if f.curved:  # the same extent in every row
                    end = [side * max(side * e for e in end)] * len(end)
                continue
            if not any(c is not None and c[1] > 0.3 for c in crossings):
                stat("ends: cannot stop")
                return None
            # stop short of it (where it is met)
            gap = rng.uniform(CLEARANCE + 4.0, CLEARANCE + 16.0) + (x.thick + f.thick) / 2
            end = [
                e if c is None else side * min(side * e, side * c[0] - gap / max(c[1], 0.3))
                for e, c in zip(end, crossings)
            ]
            if f.curved:
                end = [side * min(side * e for e in end)] * len(end)
            break
        ends[side] = end
    a0s, a1s = ends[-1], ends[+1]
    if any(a1 - a0 < 40.0 for a0, a1 in zip(a0s, a1s)) or max(a1 - a0 for a0, a1 in zip(a0s, a1s)) < 60.0:
        stat("ends: short")
        return None
    return a0s, a1s


def make_candidate(f, rng):
    g = next(gr for gr in GROUPS if gr[0] == f.group)
    strike = rng.uniform(*g[1])
    sigma = g[2] if rng.random() > f.p_antithetic else -g[2]
    dip = rng.uniform(*g[3])
    # The dip is constant down the fault: each row is the trace at ZREF moved
    # down the dip (see Fault), so that a down-dip slip lies in the surface.
    q = 0.0
    if f.cls == "A":
        length = 900.0
        e2, e3 = rng.uniform(0.003, 0.008), rng.uniform(-0.002, 0.002)
        origin = (rng.uniform(0.28, 0.72) * XMAX, rng.uniform(0.28, 0.72) * YMAX)
        rows = FULL_ROWS
        frac = 0.5
    elif f.cls == "B":
        length = rng.uniform(150, 260)
        e2, e3 = rng.uniform(0.005, 0.015), rng.uniform(-0.004, 0.004)
        origin = (rng.uniform(10, XMAX - 10), rng.uniform(10, YMAX - 10))
        r = rng.random()
        if r < 0.7:
            rows = FULL_ROWS
        elif r < 0.85:
            top = rng.uniform(290, 360)
            rows = tuple(-20 + (top + 20) * k / 3 for k in range(4))
        else:
            bottom = rng.uniform(40, 110)
            rows = tuple(bottom + (420 - bottom) * k / 3 for k in range(4))
        frac = rng.uniform(0.35, 0.65)
    else:
        length = rng.uniform(60, 140) if rng.random() < 0.8 else rng.uniform(140, 200)
        e2, e3 = rng.uniform(0.006, 0.02), rng.uniform(-0.006, 0.006)
        origin = (rng.uniform(20, XMAX - 20), rng.uniform(20, YMAX - 20))
        height = max(80.0, length * rng.uniform(0.9, 1.5))
        zc = rng.uniform(110, 270)
        lo, hi = max(zc - height / 2, -20.0), min(zc + height / 2, 420.0)
        if not ((lo <= 120 and hi >= 150) or (lo <= 231 and hi >= 261)):
            return None
        rows = tuple(lo + (hi - lo) * k / 3 for k in range(4))
        frac = rng.uniform(0.35, 0.65)
    f.curved = f.cls == "A" or rng.random() < P_CURVED[f.cls]
    b2 = rng.choice((-1, 1)) * 8 * e2 / length
    b3 = 48 * e3 / (length * length)
    if not f.curved:
        b2 = b3 = 0.0
    gz = 0.0
    # the origin is where the fault's trace is at ZREF; move it so that the
    # centre of the fault at the middle of its rows is at the sampled point
    f.setup((0.0, 0.0), strike, sigma, dip, q, b2, b3, gz, rows)
    zmid = (rows[0] + rows[-1]) / 2
    shift = f.off(0.0, zmid)
    origin = (origin[0] - shift * f.mx, origin[1] - shift * f.my)
    f.setup(origin, strike, sigma, dip, q, b2, b3, gz, rows)
    lo_len, hi_len = length * frac, length * (1 - frac)
    if f.cls == "A":
        nominal = {-1: [lo_len] * 4, +1: [hi_len] * 4}
    elif f.cls == "B":
        nominal = {s: [(lo_len if s < 0 else hi_len) * rng.uniform(0.93, 1.0) for _ in range(4)] for s in (-1, 1)}
    else:
        taper = (rng.uniform(0.7, 0.85), rng.uniform(0.93, 1.0), rng.uniform(0.93, 1.0), rng.uniform(0.7, 0.85))
        nominal = {s: [(lo_len if s < 0 else hi_len) * t for t in taper] for s in (-1, 1)}
    if f.curved:
        # the same extent in every row: the rows are then translates of one
        # another and the surface through them is a cylinder along the dip
        nominal = {s: [min(v) for _ in v] for s, v in nominal.items()}
    return nominal


STATS = {}


def stat(key):
    STATS[key] = STATS.get(key, 0) + 1


def constant_ends(ends):
    return all(abs(v - side[0]) < 1e-9 for side in ends for v in side)


def place(f, placed, rng, tries):
    for _ in range(tries):
        nominal = make_candidate(f, rng)
        if nominal is None:
            stat("height")
            continue
        ends = plan_ends(f, placed, nominal, rng)
        if ends is not None and f.curved and not constant_ends(ends):
            # a curved fault whose rows end at different places is no longer a
            # cylinder along its dip: its slip would leave the surface; flatten
            f.curved = False
            f.b2 = f.b3 = 0.0
            ends = plan_ends(f, placed, nominal, rng)
        if ends is None:
            stat("ends")
            continue
        f.set_extent(*ends)
        if max(f.visible_length(135.0), f.visible_length(246.0)) < 45.0:
            stat("visible")
            continue
        if f.cls == "A" and f.visible_length(ZREF) < 250.0:
            stat("visible")
            continue
        ok = True
        found = []
        for x in placed:
            y, o = (f, x) if f.age > x.age else (x, f)
            v, cl = verdict(y, o)
            if v == REJECT:
                stat("reject " + ("same" if x.group == f.group else "other"))
                ok = False
                break
            if v is not None:
                found.append((y, o, v, cl))
        if ok:
            return found
    return None


# ---------------------------------------------------------------- B-spline net


def basis(knots, p, n, t):
    """Values of the n B-spline basis functions of degree p at t."""
    if t >= knots[-1]:
        return [0.0] * (n - 1) + [1.0]
    vals = [1.0 if knots[i] <= t < knots[i + 1] else 0.0 for i in range(len(knots) - 1)]
    for d in range(1, p + 1):
        new = []
        for i in range(len(knots) - 1 - d):
            v = 0.0
            den = knots[i + d] - knots[i]
            if den > 0:
                v += (t - knots[i]) / den * vals[i]
            den = knots[i + d + 1] - knots[i + 1]
            if den > 0:
                v += (knots[i + d + 1] - t) / den * vals[i + 1]
            new.append(v)
        vals = new
    return vals[:n]


def uniform_knots(n, p):
    inner = n - p - 1
    return [0.0] * (p + 1) + [(k + 1) / (inner + 1) for k in range(inner)] + [1.0] * (p + 1)


def greville(knots, n, p):
    return [sum(knots[i + 1:i + p + 1]) / p for i in range(n)]


def solve(mat, rhs):
    """Gaussian elimination with partial pivoting; rhs is a list of vectors."""
    n = len(mat)
    a = [row[:] + list(r) for row, r in zip(mat, rhs)]
    w = len(a[0])
    for c in range(n):
        piv = max(range(c, n), key=lambda r: abs(a[r][c]))
        a[c], a[piv] = a[piv], a[c]
        for r in range(n):
            if r != c and a[r][c] != 0.0:
                k = a[r][c] / a[c][c]
                for j in range(c, w):
                    a[r][j] -= k * a[c][j]
    return [[a[r][j] / a[r][r] for j in range(n, w)] for r in range(n)]


def control_net(grid):
    """The control net (default clamped uniform knots, degree 3, or lower if the
    net is small) whose surface passes through grid at the Greville abscissae."""
    rows, cols = len(grid), len(grid[0])
    pu, pv = min(3, rows - 1), min(3, cols - 1)
    ku, kv = uniform_knots(rows, pu), uniform_knots(cols, pv)
    gu, gv = greville(ku, rows, pu), greville(kv, cols, pv)
    nv = [basis(kv, pv, cols, t) for t in gv]
    nu = [basis(ku, pu, rows, t) for t in gu]
    half = [solve(nv, row) for row in grid]  # per row: points along v
    out = [[None] * cols for _ in range(rows)]
    for j in range(cols):
        col = solve(nu, [half[i][j] for i in range(rows)])
        for i in range(rows):
            out[i][j] = col[i]
    return out


def grid_params(n, control):
    if control:
        p = min(3, n - 1)
        return greville(uniform_knots(n, p), n, p)
    return [k / (n - 1) for k in range(n)]


# ---------------------------------------------------------------- colours


def shade(hexcol, k):
    r, g, b = (int(hexcol[i:i + 2], 16) for i in (1, 3, 5))
    if k >= 0:
        r, g, b = (c + (255 - c) * k for c in (r, g, b))
    else:
        r, g, b = (c * (1 + k) for c in (r, g, b))
    return "#%02x%02x%02x" % tuple(int(round(c)) for c in (r, g, b))


# ---------------------------------------------------------------- the network


def build():
    rng = random.Random(SEED)
    faults = []
    for g in GROUPS:
        for cls, count in zip("ABC", g[6]):
            for _ in range(count):
                f = Fault(g, cls, rng)
                faults.append(f)
    # ages: the set's, plus a rank within it; two short NW faults reactivated late
    for f in faults:
        f.age = f.gen + rng.random()
    late = [f for f in faults if f.group == "NW" and f.cls == "C"][:2]
    for f in late:
        f.age = 5 + rng.random()
    for f in faults:
        f.p_antithetic = 0.0 if f.cls == "A" else 0.25
        if f.cls == "A":
            f.thick = rng.choice((2.0, 2.5, 3.0))
        elif f.cls == "B":
            f.thick = round(rng.uniform(0.8, 2.0), 1)
        else:
            f.thick = round(rng.uniform(0.3, 1.0), 1)
    bare = [f for f in faults if f.cls == "C"]
    rng.shuffle(bare)
    for f in bare[:4]:
        f.thick = 0.0
    # placement: masters, then medium, then short faults, each class shuffled
    order = []
    for cls in "ABC":
        part = [f for f in faults if f.cls == cls]
        rng.shuffle(part)
        order.extend(part)
    placed, relations = [], []
    for f in order:
        found = place(f, placed, rng, 3000 if f.cls != "C" else 4000)
        if found is None:
            sys.exit(
                "powerhouse.py: could not place fault %d (%s, class %s); candidates dropped: %s"
                % (len(placed) + 1, f.group, f.cls, sorted(STATS.items()))
            )
        placed.append(f)
        relations.extend(found)
    # names in the order met going east at ZREF (or the middle of the fault)
    def key(f):
        z = min(max(ZREF, f.zlo), f.zhi)
        a0, a1 = f.ext(z)
        pts = [f.plan(a0 + (a1 - a0) * k / 20, z) for k in range(21)]
        pts = [p for p in pts if inside(p)] or pts
        return (sum(p[0] for p in pts) / len(pts), sum(p[1] for p in pts) / len(pts))

    for i, f in enumerate(sorted(placed, key=key)):
        f.name = "f%d" % (101 + i)
    return placed, relations, rng


def decorate(faults, relations, rng):
    """Slips, colours, control nets and relation modes."""
    cutters = {id(y) for y, o, v, cl in relations if v == "cuts"}
    for f in faults:
        r = rng.random()
        f.sense, f.rake = (1, 0.0) if r < 0.78 else ((-1, 0.0) if r < 0.88 else (1, rng.choice((-1, 1)) * rng.uniform(15, 35)))
        if f.curved:
            f.rake = 0.0  # only the dip direction lies in a curved fault everywhere
        if f.thick > 0 and id(f) in cutters:
            cap = {"A": (1.2, 2.4), "B": (0.4, 1.4), "C": (0.1, 0.5)}[f.cls]
            mag = min(rng.uniform(*cap), f.thick)
            f.slip = f.slip_at(0.0, ZREF, mag, f.sense, f.rake)
        else:
            f.slip = None
        k = 0.0 if f.cls == "A" else rng.uniform(-0.12, 0.38)
        f.color = shade(f.color_base, k)
        f.control = f.cls != "A" and rng.random() < 0.15
    rels = []
    for y, o, v, cl in relations:
        if v == "abuts":
            rels.append(("abuts", y, o, ""))
            continue
        mode = ""
        if y.cls in "AB" and y.thick > 0 and rng.random() < (0.65 if y.cls == "A" else 0.35):
            mag = rng.uniform(3.0, 6.0) if y.cls == "A" else rng.uniform(1.5, 4.0)
            mag = max(mag, y.thick + 0.5)
            s = y.slip_at(0.0, ZREF, mag, y.sense, y.rake)
            mode = " large slip (%s, %s, %s)" % tuple(num(v, 4) for v in s)
        elif y.slip is not None and rng.random() < 0.5:
            mode = " small"
        rels.append(("cuts", y, o, mode))
    return one_mode_per_cutting_fault(one_slip_per_cutting_fault(rels))


def one_slip_per_cutting_fault(rels):
    """The slip belongs to the cutting fault (block kinematics: one
    displacement of its hanging-wall block; W0705 otherwise): each fault
    whose cuts would give different slips keeps the one most of its cuts
    use (a `small` cut uses the fault's own; ties: the largest), as its own
    `slip`, and its cuts carry only their mode."""
    used = {}
    for _, y, _, mode in rels:
        if mode.startswith(" large slip"):
            s = tuple(float(v) for v in mode[len(" large slip ("):-1].split(","))
        elif y.slip is not None:
            s = tuple(float(num(v, 4)) for v in y.slip)
        else:
            continue
        counts = used.setdefault(id(y), (y, {}))[1]
        counts[s] = counts.get(s, 0) + 1
    for y, counts in used.values():
        y.slip = max(counts, key=lambda s: (counts[s], sum(v * v for v in s)))
    return [(v, y, o, " large" if mode.startswith(" large slip") else mode) for v, y, o, mode in rels]


def one_mode_per_cutting_fault(rels):
    """The displacement belongs to the cutting fault (issue 12): one rigid
    move of its hanging-wall block (`large`) or one drag field (`small`),
    alike for every older part it moves. A fault whose cuts would mix the
    two (an unmarked cut is `small` when the fault's |slip| is at most its
    thickness) moves the faults it does not cut as a block (a step) but drags
    the ones it cuts `small`, so near it the junction of a dragged fault and
    a fault moved as a block opens (W0706, and overlaps). Such a fault's
    `small` cuts become `large`; the others are written as before."""
    def effective(y, mode):
        if mode:
            return mode.strip()
        if y.slip is None:
            return None
        return "small" if math.sqrt(sum(v * v for v in y.slip)) <= y.thick else "large"

    blocks = set()
    for _, y, _, mode in rels:
        if effective(y, mode) == "large":
            blocks.add(id(y))
    out = []
    for kind, y, o, mode in rels:
        if kind == "cuts" and id(y) in blocks and effective(y, mode) == "small":
            mode = " large"
        out.append((kind, y, o, mode))
    return out


def after_relations(faults, rels, rng):
    """A few order-only relations between faults of different sets that come
    near each other without touching."""
    paired = {frozenset((id(y), id(o))) for _, y, o, _ in rels}
    cands = []
    for i, a in enumerate(faults):
        for b in faults[i + 1:]:
            if a.group == b.group or frozenset((id(a), id(b))) in paired:
                continue
            y, o = (a, b) if a.age > b.age else (b, a)
            z = 190.0
            if not (y.exists(z) and o.exists(z)):
                continue
            d = min(o.dist(t, z) for t in y.tips(z) if inside(t)) if any(inside(t) for t in y.tips(z)) else 1e9
            if d < 45.0:
                cands.append((y.name, o.name, y, o))
    cands.sort(key=lambda c: (c[0], c[1]))
    rng.shuffle(cands)
    return [("after", y, o, "") for _, _, y, o in cands[:5]]


# ---------------------------------------------------------------- output


def fault_text(f):
    out = ["fault %s {" % f.name]
    kind = "master fault" if f.cls == "A" else "group"
    extra = ", bare surface" if f.thick == 0 else ""
    label = "%s %s" % ("nearly EW" if f.group == "EW" else f.group, kind)
    out.append('    label "F%s, %s%s";' % (f.name[1:], label, extra))
    out.append("    thickness %s;" % ("%.1f" % f.thick))
    if f.slip is not None:
        out.append("    slip (%s, %s, %s);" % tuple(num(v, 4) for v in f.slip))
    out.append('    color "%s";' % f.color)
    cols = 7 if f.cls == "A" else 5
    if f.cls == "A":
        out.append("    resolution %s;" % MASTER_RESOLUTION.get(f.name, "30 x 80"))
    us = grid_params(4, f.control)
    vs = grid_params(cols, f.control)
    grid = []
    for i, u in enumerate(us):
        z = f.rows[0] + (f.rows[-1] - f.rows[0]) * u
        a0, a1 = f.ext(z)
        grid.append([f.point3(a0 + (a1 - a0) * v, z) for v in vs])
    if f.control:
        grid = control_net(grid)
    out.append("    %s {" % ("control" if f.control else "through"))
    for row in grid:
        out.append("        %s;" % " ".join("(%s, %s, %s)" % tuple(num(c, 4) for c in p) for p in row))
    out.append("    }")
    out.append("}")
    return "\n".join(out)


def main():
    faults, relations, rng = build()
    rels = decorate(faults, relations, rng)
    rels += after_relations(faults, rels, rng)
    counts = {g[0]: sum(1 for f in faults if f.group == g[0]) for g in GROUPS}
    kinds = {k: sum(1 for r in rels if r[0] == k) for k in ("cuts", "abuts", "after")}
    lines = [
        "// Huizhou powerhouse (synthetic): 67 faults of the underground powerhouse",
        "// area of the Huizhou pumped-storage hydroplant, after the NURBS fault-network",
        "// paper (section 5: the trial heading exposes 67 faults in five strike groups,",
        "// NW, NNW and NE in majority). Fictional but plausible, NOT survey data: the",
        "// groups, counts, ages and relations are invented after the paper's description.",
        "//",
        "// Generated by scripts/powerhouse.py (seed %d); do not edit by hand, rerun" % SEED,
        "//     python3 scripts/powerhouse.py > examples/powerhouse.fault",
        "// Block kinematics (issue 12): a cutting fault moves its whole hanging-wall",
        "// block by one slip, so each fault whose cuts were drawn with different",
        "// slips keeps the one most of them use (ties: the largest; for f125, whose",
        "// ten cuts all differ, 5.9 m), on the fault, and its cuts carry none; and",
        "// one mode: a fault with a `large` cut has all its cuts `large` (its block",
        "// moves rigidly, so a fault it drags would part from the faults it moves).",
        "// Resolution (issue 12): the masters are sampled 30 x 80, but f126 and f136",
        "// 30 x 160 and f133 80 x 160: at 30 x 80 their chords sagged up to 2 mm off",
        "// their NURBS surfaces where younger faults end on them, and those parts, cut",
        "// on the exact surface, poked through (W0720 with a resolution help).",
        "//",
        "// A %s x %s x %s m block of granite in a local grid (x east, y north, z" % (num(XMAX), num(YMAX), num(ZMAX)),
        "// elevation, m) around the two powerhouse caverns, 152 x 21.5 x 49.4 m as the",
        "// paper gives them, placed here (the paper gives no coordinates): parallel, long",
        "// axes at azimuth 35, 70 m apart centre to centre, centred at elevation 135 (floor",
        "// 110.3, crown 159.7), so that plan EL135 cuts them at mid-height; an access",
        "// tunnel (horseshoe 8 x 9) from the east edge to PH_B's south end at floor",
        "// level, and a ventilation and cable shaft (circle 7) up from PH_A's crown",
        "// through plan EL246, which shows the caverns' projection (dashed), as the",
        "// paper's plans show the powerhouses.",
        "// Strike groups, oldest first: NE %d, NW %d and NNW %d (one generation), nearly"
        % (counts["NE"], counts["NW"], counts["NNW"]),
        "// EW %d, NNE %d; two NW faults are late reactivations. Six master faults cross"
        % (counts["EW"], counts["NNE"]),
        "// the block (2-3 m thick), 18 medium faults are 150-300 m long, the others are",
        "// short (60-200 m), limited in height and 0.3-1 m thick, four of them bare",
        "// surfaces. Dips 60-88 degrees, slips mostly normal dip-slip. Each fault is a",
        "// 4 x 5 (masters 4 x 7) grid of picks at four elevations, a few a control net.",
        "// Most faults are planar; the masters and a few others are curved along the",
        "// strike only (each row of picks the same trace moved down the dip), so that",
        "// every slip, down the dip, lies in its fault wherever it cuts another.",
        "// Relations: %d cuts, %d abuts, %d after, the younger fault always first."
        % (kinds["cuts"], kinds["abuts"], kinds["after"]),
        "",
        'model "Huizhou powerhouse (synthetic)" {',
        "    units m;",
        "    bounds (0, 0, 0) to (%s, %s, %s);" % (num(XMAX), num(YMAX), num(ZMAX)),
        "    resolution 30 x 40;",
        "    tolerance 0.001;",
        "}",
    ]
    for g in GROUPS:
        members = sorted((f for f in faults if f.group == g[0]), key=lambda f: f.name)
        lines.append("")
        lines.append("// %s: %d faults." % (GROUP_TEXT[g[0]], len(members)))
        for i, f in enumerate(members):
            if i:
                lines.append("")
            lines.append(fault_text(f))
    titles = {
        "cuts": "// Cuts: the younger fault breaks the older one (slip: the hanging wall's offset).",
        "abuts": "// Abutments: the younger fault ends on the older one.",
        "after": "// Order only: younger, near but not touching.",
    }
    for kind in ("cuts", "abuts", "after"):
        part = sorted((r for r in rels if r[0] == kind), key=lambda r: (r[1].name, r[2].name))
        if not part:
            continue
        lines.append("")
        lines.append(titles[kind])
        for _, y, o, mode in part:
            lines.append("%s %s %s%s;" % (y.name, kind, o.name, mode))
    lines.append("")
    lines.append("// The excavations: the two powerhouse caverns, the access tunnel and the shaft.")
    lines.extend(EXCAVATIONS.strip("\n").split("\n"))
    lines.append("")
    lines.append("// The plans of the paper's figure 11 and a south-north section across the block.")
    lines.append("profile EL135 { elevation 135; }")
    lines.append("profile EL246 { elevation 246; }")
    lines.append("profile AA { section (%s, 0) to (%s, %s); }" % (num(XMAX / 2), num(XMAX / 2), num(YMAX)))
    sys.stdout.write("\n".join(lines) + "\n")


# The excavations, in faultline fmt's canonical layout (see the header).
EXCAVATIONS = """
excavation PH_A {
    label "Powerhouse A";
    box (210, 190, 135) size (152, 21.5, 49.4) azimuth 35;
}

excavation PH_B {
    label "Powerhouse B";
    box (267.3, 149.8, 135) size (152, 21.5, 49.4) azimuth 35;
}

tunnel access {
    label "Access tunnel";
    axis {
        (480, 30, 121)
        (330, 45, 117)
        (223.1, 86.7, 114.8)
    }
    section horseshoe 8 x 9;
}

tunnel shaft {
    label "Ventilation and cable shaft";
    axis {
        (210, 190, 159.7)
        (210, 190, 330)
    }
    section circle 7;
}
"""


if __name__ == "__main__":
    main()
