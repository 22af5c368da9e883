#!/usr/bin/env python3
"""Reference data for tests/nurbs.rs: points and unit normals of rational
NURBS surfaces evaluated by two independent kernels.

    pip install geomdl cadquery-ocp
    python3 scripts/nurbs_reference.py > tests/data/nurbs_reference.json

Kernels
  * NURBS-Python (geomdl), pure Python: NURBS.Surface, evaluate_single for the
    point, operations.normal (S_u x S_v normalised, from derivatives(u, v, 1)).
  * OpenCascade through cadquery-ocp (optional; skipped if it does not import):
    Geom_BSplineSurface.D1, normal = D1U ^ D1V normalised.
The script checks that both kernels agree to 1e-11 before writing anything.

Conventions and how they map onto faultline's
  * Control net: faultline stores nu rows (u index i) of nv points (v index j),
    flat index i * nv + j. geomdl's flat ctrlpts list is the same ("the v index
    varies first", BSpline.Surface.set_ctrlpts: ctrlpts2d[i][j] =
    ctrlpts[j + i * size_v]) with ctrlpts_size_u = nu, ctrlpts_size_v = nv.
    OCC's TColgp_Array2OfPnt is 1-based, Poles(i + 1, j + 1), rows along U.
  * Weights: faultline takes Cartesian points plus weights and stores
    (w x, w y, w z, w). geomdl's NURBS ctrlptsw setter takes that same weighted
    form, so it is given [w x, w y, w z, w] explicitly (its `ctrlpts` setter
    would take unweighted points). OCC takes Cartesian poles plus weights.
  * Knots: geomdl normalises knot vectors to [0, 1] by default and requires
    parameters in [0, 1]; all knot vectors here are on [0, 1] already and
    normalize_kv=False is passed so that they are used verbatim. OCC takes
    distinct knots with multiplicities; they are derived from the full vector.
  * Knot spans: geomdl, OCC and faultline all use the span with
    knots[i] <= u < knots[i+1] (the last span at u = 1). At an interior knot of
    multiplicity >= degree the surface is only C0 and the normal depends on
    that choice; such samples are flagged "normal_defined": false and only
    their points are compared.
"""

import datetime
import json
import math
import random
import sys

import geomdl
from geomdl import NURBS, operations

try:
    from OCP.Geom import Geom_BSplineSurface
    from OCP.gp import gp_Pnt, gp_Vec
    from OCP.TColgp import TColgp_Array2OfPnt
    from OCP.TColStd import TColStd_Array1OfInteger, TColStd_Array1OfReal, TColStd_Array2OfReal
    HAVE_OCC = True
except ImportError:
    try:  # OCP >= 8 exposes the collections under OCP.collections
        from OCP.Geom import Geom_BSplineSurface
        from OCP.gp import gp_Pnt, gp_Vec
        from OCP.collections import (Array1_double as TColStd_Array1OfReal,
                                     Array1_int as TColStd_Array1OfInteger,
                                     Array2_double as TColStd_Array2OfReal,
                                     Array2_gp_Pnt as TColgp_Array2OfPnt)
        HAVE_OCC = True
    except ImportError:
        HAVE_OCC = False

SEED = 20240611


def knots_with(degree, count, interior):
    """Clamped knot vector on [0, 1] with the given sorted interior knots."""
    assert len(interior) == count - degree - 1
    return [0.0] * (degree + 1) + list(interior) + [1.0] * (degree + 1)


def random_interior(rng, degree, count, allow_repeat):
    """Sorted interior knots; with allow_repeat some are doubled (always the
    first one when allow_repeat == "first"), never beyond degree - 1."""
    n = count - degree - 1
    out = []
    while len(out) < n:
        k = round(rng.uniform(0.05, 0.95), 6)
        mult = 1
        force = allow_repeat == "first" and not out
        if allow_repeat and degree >= 3 and (force or rng.random() < 0.4):
            mult = min(degree - 1, n - len(out), 2)  # keep C1: normals defined
        if k not in out:
            out.extend([k] * mult)
    return sorted(out)


def case(rng, name, p, q, nu, nv, wmin, wmax, repeat=True):
    ku = knots_with(p, nu, random_interior(rng, p, nu, repeat))
    kv = knots_with(q, nv, random_interior(rng, q, nv, repeat))
    pts, ws = [], []
    for i in range(nu):
        for j in range(nv):
            x = 100.0 * i / (nu - 1) + rng.uniform(-8, 8)
            y = 70.0 * j / (nv - 1) + rng.uniform(-8, 8)
            z = 40.0 * math.sin(x / 45.0) * math.cos(y / 30.0) + rng.uniform(-10, 10)
            pts.append([x, y, z])
            # log-uniform weights between wmin and wmax, with both ends present
            ws.append(math.exp(rng.uniform(math.log(wmin), math.log(wmax))))
    ws[0], ws[-1] = wmin, wmax
    return dict(name=name, degree_u=p, degree_v=q, knots_u=ku, knots_v=kv,
                nu=nu, nv=nv, points=pts, weights=ws)


def params(rng, s):
    """About 20 (u, v) pairs: domain ends, interior knots, random values."""
    iu = sorted(set(s["knots_u"][s["degree_u"] + 1:s["nu"]]))
    iv = sorted(set(s["knots_v"][s["degree_v"] + 1:s["nv"]]))
    special_u = [0.0, 1.0] + iu[:3]
    special_v = [0.0, 1.0] + iv[:3]
    out = [(0.0, 0.0), (1.0, 1.0), (0.0, 1.0), (1.0, 0.0)]
    out += [(u, rng.random()) for u in special_u]
    out += [(rng.random(), v) for v in special_v]
    while len(out) < 22:
        out.append((rng.random(), rng.random()))
    return out


def multiplicity(knots, t):
    return sum(1 for k in knots if k == t)


def normal_defined(s, u, v):
    def ok(knots, degree, t):
        interior = 0.0 < t < 1.0
        return not (interior and multiplicity(knots, t) >= degree)
    return ok(s["knots_u"], s["degree_u"], u) and ok(s["knots_v"], s["degree_v"], v)


def geomdl_surface(s):
    g = NURBS.Surface(normalize_kv=False)
    g.degree_u, g.degree_v = s["degree_u"], s["degree_v"]
    g.ctrlpts_size_u, g.ctrlpts_size_v = s["nu"], s["nv"]
    g.ctrlptsw = [[w * c for c in p] + [w] for p, w in zip(s["points"], s["weights"])]
    g.knotvector_u, g.knotvector_v = s["knots_u"], s["knots_v"]
    return g


def distinct(knots):
    vals, mults = [], []
    for k in knots:
        if vals and vals[-1] == k:
            mults[-1] += 1
        else:
            vals.append(k)
            mults.append(1)
    return vals, mults


def occ_surface(s):
    nu, nv = s["nu"], s["nv"]
    poles = TColgp_Array2OfPnt(1, nu, 1, nv)
    weights = TColStd_Array2OfReal(1, nu, 1, nv)
    for i in range(nu):
        for j in range(nv):
            p = s["points"][i * nv + j]
            poles.SetValue(i + 1, j + 1, gp_Pnt(*p))
            weights.SetValue(i + 1, j + 1, s["weights"][i * nv + j])
    arrays = []
    for knots in (s["knots_u"], s["knots_v"]):
        vals, mults = distinct(knots)
        kv = TColStd_Array1OfReal(1, len(vals))
        km = TColStd_Array1OfInteger(1, len(vals))
        for k, (a, m) in enumerate(zip(vals, mults)):
            kv.SetValue(k + 1, a)
            km.SetValue(k + 1, m)
        arrays += [kv, km]
    return Geom_BSplineSurface(poles, weights, arrays[0], arrays[2], arrays[1], arrays[3],
                               s["degree_u"], s["degree_v"], False, False)


def unit(v):
    n = math.sqrt(sum(c * c for c in v))
    return [c / n for c in v]


def occ_eval(surf, u, v):
    p, du, dv = gp_Pnt(), gp_Vec(), gp_Vec()
    surf.D1(u, v, p, du, dv)
    n = du.Crossed(dv)
    return [p.X(), p.Y(), p.Z()], unit([n.X(), n.Y(), n.Z()])


def close(a, b, scale, tol=1e-11):
    return max(abs(x - y) for x, y in zip(a, b)) <= tol * scale


def evaluate(rng, s):
    g = geomdl_surface(s)
    o = occ_surface(s) if HAVE_OCC else None
    size = max(max(abs(c) for c in p) for p in s["points"])
    samples = []
    for u, v in params(rng, s):
        point = list(g.evaluate_single((u, v)))
        _, nrm = operations.normal(g, (u, v))
        sample = dict(u=u, v=v, point=point, normal=list(nrm),
                      normal_defined=normal_defined(s, u, v))
        if o is not None:
            op, on = occ_eval(o, u, v)
            assert close(op, point, size), (s["name"], u, v, op, point)
            if sample["normal_defined"]:
                assert close(on, nrm, 1.0), (s["name"], u, v, on, nrm)
        samples.append(sample)
    s["samples"] = samples
    return s


def main():
    rng = random.Random(SEED)
    specs = [
        ("bilinear_1x1", 1, 1, 2, 3, 0.1, 10.0),
        ("linear_by_quintic_2x5", 1, 5, 3, 8, 0.1, 10.0),
        ("quadratic_by_cubic", 2, 3, 5, 6, 0.1, 10.0),
        ("bicubic_double_knots", 3, 3, 8, 7, 0.1, 10.0, "first"),
        ("quartic_by_linear", 4, 1, 7, 4, 0.2, 5.0),
        ("quintic_by_quadratic", 5, 2, 9, 5, 0.1, 10.0),
        ("bezier_cubic_by_quartic", 3, 4, 4, 5, 0.5, 2.0),
        ("quintic_by_quintic", 5, 5, 8, 9, 0.1, 10.0),
    ]
    surfaces = [evaluate(rng, case(rng, *spec)) for spec in specs]
    tools = {"geomdl": geomdl.__version__}
    if HAVE_OCC:
        import OCP
        tools["cadquery-ocp"] = getattr(OCP, "__version__", "unknown")
    doc = dict(
        note=("Points and unit normals (S_u x S_v normalised) of rational NURBS "
              "surfaces, evaluated by NURBS-Python (geomdl) and cross-checked "
              "against OpenCascade (Geom_BSplineSurface.D1) to 1e-11 when "
              "cadquery-ocp is installed. Control points row-major i * nv + j "
              "(u rows, v along a row), Cartesian, with separate weights. "
              "Generated by scripts/nurbs_reference.py; do not edit by hand."),
        tools=tools,
        python=sys.version.split()[0],
        date=datetime.date.today().isoformat(),
        seed=SEED,
        surfaces=surfaces,
    )
    json.dump(doc, sys.stdout, indent=1)
    sys.stdout.write("\n")


if __name__ == "__main__":
    main()
