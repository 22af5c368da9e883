#!/usr/bin/env python3
"""Reads faultline's exchange formats back with independent readers.

    check-exports.py DIR STEM...

For each STEM, the outputs of `faultline build STEM.fault --format all -o DIR`
are read: the .vtk by meshio, the .obj (+ .mtl) by trimesh, the .dxf by ezdxf,
and the .ts by the small TSurf reader below, written from the format's
published description (GOCAD ASCII: a `GOCAD TSurf 1` line opens an object,
`HEADER { key: value ... }`, `TFACE` opens a face, `VRTX id x y z` / `PVRTX`
and `ATOM id vertex` / `PATOM` give 1-based vertex ids, `TRGL a b c` a
triangle, `END` closes the object). The .glb is the reference (and is read by
trimesh too, as scripts/part-overlaps reads it): every part it
holds must be in each format, with the same triangle count, closed by vertex
ids when it is a body (thickness > 0), and with the same vertices: each
exported f64 vertex, less the glb's origin and rounded to f32, is one of the
glb's f32 positions of that part and every glb position is one of them (the
glb computes `f32(p - origin)` the same way, so the sets are equal exactly).
The DXF's profile outlines must lie on their profile's plane.

Prints `N passed, M failed` and exits 1 if any check failed.
"""

import json
import re
import struct
import sys
from collections import Counter
from pathlib import Path

import ezdxf
import meshio
import numpy as np
import trimesh

RESULTS = {"passed": 0, "failed": 0}


def check(ok, what):
    if ok:
        RESULTS["passed"] += 1
    else:
        RESULTS["failed"] += 1
        print(f"FAILED: {what}")


# ---- the reference: the glb ---------------------------------------------------


def read_glb(path):
    """Parts of a .glb: name -> dict(fault, thickness, positions f32, triangles)."""
    data = path.read_bytes()
    magic, _version, _length = struct.unpack_from("<4sII", data, 0)
    assert magic == b"glTF"
    json_len, _ = struct.unpack_from("<II", data, 12)
    doc = json.loads(data[20 : 20 + json_len])
    bin_start = 20 + json_len + 8
    binary = data[bin_start:]

    def accessor(i, dtype, width):
        acc = doc["accessors"][i]
        view = doc["bufferViews"][acc["bufferView"]]
        start = view.get("byteOffset", 0) + acc.get("byteOffset", 0)
        count = acc["count"] * width
        arr = np.frombuffer(binary, dtype=dtype, count=count, offset=start)
        return arr.reshape(-1, width) if width > 1 else arr

    extras = doc["scenes"][0]["extras"]
    origin = np.array(extras["origin"], dtype=np.float64)
    parts = {}
    order = []
    lines = []
    # The default scene's root holds the parts, the excavations and the
    # relations' lines; the fault blocks are a scene of their own.
    top = doc["nodes"][doc["scenes"][0]["nodes"][0]]
    for node in (doc["nodes"][i] for i in top.get("children", [])):
        node_extras = node.get("extras", {})
        if node_extras.get("kind") == "excavation":
            continue
        if "relation" in node_extras:
            # An intersection line's node: one mesh, one LINES primitive
            # (trimesh cannot merge a mesh's LINES primitives).
            prims = doc["meshes"][node["mesh"]]["primitives"]
            check(len(prims) == 1, f"glb {node['name']}: one primitive")
            prim = prims[0]
            check(prim.get("mode") == 1, f"glb {node['name']}: mode LINES")
            line = {
                "relation": node_extras["relation"],
                "layer": "-".join([node_extras["younger"], node_extras["kind"], node_extras["older"]]),
                "wall": node_extras["wall"],
                "length": node_extras["length"],
                "positions": accessor(prim["attributes"]["POSITION"], "<f4", 3),
                "indices": accessor(prim["indices"], "<u4", 1),
            }
            check(node["name"] == line_name(line), f"glb {node['name']}: named after its relation and wall")
            lines.append(line)
            continue
        part = {
            "fault": node_extras.get("fault"),
            "thickness": node_extras.get("thickness", 0.0),
            "positions": np.zeros((0, 3), np.float32),
            "triangles": np.zeros((0, 3), np.int64),
        }
        if "mesh" in node:
            prim = doc["meshes"][node["mesh"]]["primitives"][0]
            part["positions"] = accessor(prim["attributes"]["POSITION"], "<f4", 3)
            part["triangles"] = accessor(prim["indices"], "<u4", 1).reshape(-1, 3)
        parts[node["name"]] = part
        order.append(node["name"])
    extras["lines"] = lines
    return origin, parts, order, extras


def line_name(line):
    return line["relation"] + (f" {line['wall']}" if line["wall"] else "")


def check_line(fmt, line, points, origin, tolerance):
    """An exported intersection line: its f64 points, less the origin and
    rounded to f32, are the glb line's, and its length is the glb's."""
    name = line_name(line)
    check(same_vertices(points, line["positions"], origin), f"{fmt} line {name}: points where the glb has them")
    p = np.asarray(points, np.float64)
    length = float(np.sum(np.linalg.norm(np.diff(p, axis=0), axis=1))) if len(p) > 1 else 0.0
    check(abs(length - line["length"]) <= tolerance, f"{fmt} line {name}: length {length} as the glb says")


def same_vertices(exported, glb_positions, origin):
    """The exported f64 vertices, less the origin and rounded to f32, are
    exactly the glb's f32 positions (as sets)."""
    ours = np.unique((np.asarray(exported, np.float64) - origin).astype(np.float32), axis=0)
    theirs = np.unique(glb_positions, axis=0)
    return ours.shape == theirs.shape and bool(np.all(ours == theirs))


def closed_by_ids(triangles):
    """Every directed edge once, and its reverse once: closed and oriented."""
    directed = Counter()
    for a, b, c in np.asarray(triangles).tolist():
        for e in ((a, b), (b, c), (c, a)):
            directed[e] += 1
    return len(directed) > 0 and all(
        n == 1 and directed.get((b, a)) == 1 for (a, b), n in directed.items()
    )


def check_part(fmt, name, ref, positions, triangles, origin):
    check(len(triangles) == len(ref["triangles"]), f"{fmt} {name}: triangle count")
    used = np.asarray(positions)[np.unique(np.asarray(triangles, np.int64))] if len(triangles) else []
    check(same_vertices(used, ref["positions"], origin), f"{fmt} {name}: vertices where the glb has them")
    if ref["thickness"] > 0:
        check(closed_by_ids(triangles), f"{fmt} {name}: closed body")


# ---- TSurf, read from the format's description ----------------------------------


def read_tsurf(path):
    """Objects of a GOCAD ASCII file: list of dict(name, header, crs, ids, positions, triangles)."""
    objects = []
    obj = None
    in_header = in_crs = False
    for raw in path.read_text().splitlines():
        line = raw.strip()
        if not line or line.startswith("#"):
            continue
        if line.startswith("GOCAD "):
            obj = {"type": line.split()[1], "header": {}, "crs": {}, "ids": [], "positions": {}, "triangles": [], "segs": [], "faces": 0, "props": {}}
            continue
        if obj is None:
            raise ValueError(f"data outside an object: {line}")
        if in_header:
            if line == "}":
                in_header = False
            else:
                key, _, value = line.partition(":")
                obj["header"][key.strip()] = value.strip()
            continue
        if in_crs:
            if line == "END_ORIGINAL_COORDINATE_SYSTEM":
                in_crs = False
            else:
                key, _, value = line.partition(" ")
                obj["crs"][key] = value
            continue
        word, *rest = line.split()
        if word == "HEADER":
            in_header = True
        elif word == "GOCAD_ORIGINAL_COORDINATE_SYSTEM":
            in_crs = True
        elif word in ("TFACE", "TSURF"):
            obj["faces"] += 1
        elif word in ("VRTX", "PVRTX"):
            vid = int(rest[0])
            obj["ids"].append(vid)
            obj["positions"][vid] = [float(x) for x in rest[1:4]]
        elif word in ("ATOM", "PATOM"):
            vid = int(rest[0])
            obj["ids"].append(vid)
            obj["positions"][vid] = obj["positions"][int(rest[1])]
        elif word == "SEG":
            obj["segs"].append([int(x) for x in rest[:2]])
        elif word == "TRGL":
            obj["triangles"].append([int(x) for x in rest[:3]])
        elif word == "END":
            objects.append(obj)
            obj = None
        else:
            obj["props"][word] = " ".join(rest)
    return objects


def check_tsurf_lines(objects, origin, lines, tolerance):
    plines = [o for o in objects if o["type"] == "PLine"]
    check([o["header"].get("name") for o in plines] == [line_name(l) for l in lines], "ts: one PLine per glb line, in order")
    for o, line in zip(plines, lines):
        name = line_name(line)
        check(o["ids"] == list(range(1, len(o["ids"]) + 1)), f"ts line {name}: 1-based ascending ids")
        segs = o["segs"]
        chained = all(a in o["positions"] and b in o["positions"] for a, b in segs) and all(
            segs[k][1] == segs[k + 1][0] for k in range(len(segs) - 1))
        check(len(segs) > 0 and chained, f"ts line {name}: SEGs chain through existing vertices")
        if chained and segs:
            points = [o["positions"][segs[0][0]]] + [o["positions"][b] for _, b in segs]
            check_line("ts", line, points, origin, tolerance)


def check_tsurf(path, origin, parts, units, lines, tolerance):
    objects = read_tsurf(path)
    check_tsurf_lines(objects, origin, lines, tolerance)
    objects = [o for o in objects if o["type"] == "TSurf"]
    check([o["header"].get("name") for o in objects] == list(parts), "ts: one object per part, in order")
    for o in objects:
        name = o["header"].get("name")
        ref = parts.get(name)
        if ref is None:
            continue
        check(o["type"] == "TSurf" and o["faces"] == 1, f"ts {name}: a TSurf with one TFACE")
        check(o["ids"] == list(range(1, len(o["ids"]) + 1)), f"ts {name}: 1-based ascending ids")
        check(o["crs"].get("ZPOSITIVE") == "Elevation", f"ts {name}: ZPOSITIVE Elevation")
        check(o["crs"].get("AXIS_UNIT") == " ".join([f'"{units}"'] * 3), f"ts {name}: units")
        check(o["props"].get("GEOLOGICAL_TYPE") == "fault", f"ts {name}: GEOLOGICAL_TYPE fault")
        check(o["props"].get("GEOLOGICAL_FEATURE") == ref["fault"], f"ts {name}: its fault")
        check(len(o["header"].get("*solid*color", "").split()) == 4, f"ts {name}: a colour")
        ok_refs = all(v in o["positions"] for t in o["triangles"] for v in t)
        check(ok_refs, f"ts {name}: triangles name existing vertices")
        if not ok_refs:
            continue
        ids = sorted(o["positions"])
        index = {v: i for i, v in enumerate(ids)}
        positions = np.array([o["positions"][v] for v in ids]).reshape(-1, 3)
        triangles = np.array([[index[v] for v in t] for t in o["triangles"]], np.int64).reshape(-1, 3)
        check_part("ts", name, ref, positions, triangles, origin)


# ---- VTK, OBJ, DXF by their packages ----------------------------------------------


def check_vtk(path, origin, parts, order, faults, lines, tolerance):
    mesh = meshio.read(path)
    segs = mesh.cells_dict.get("line", np.zeros((0, 2), np.int64))
    line_of = np.asarray(mesh.cell_data_dict["line"]["line"]).reshape(-1) if len(segs) else np.zeros(0)
    check(len(set(line_of.tolist())) == len(lines), "vtk: line cells for every glb line")
    for j, line in enumerate(lines):
        mine = segs[line_of == j]
        chained = len(mine) > 0 and bool(np.all(mine[1:, 0] == mine[:-1, 1]))
        check(chained, f"vtk line {line_name(line)}: segments end to end")
        if chained:
            check_line("vtk", line, mesh.points[np.concatenate([mine[:1, 0], mine[:, 1]])], origin, tolerance)
    check(mesh.points.dtype == np.float64, "vtk: double points")
    tris = mesh.cells_dict.get("triangle", np.zeros((0, 3), np.int64))
    part_of = np.asarray(mesh.cell_data_dict["part"]["triangle"]).reshape(-1)
    fault_of = np.asarray(mesh.cell_data_dict["fault"]["triangle"]).reshape(-1)
    thick_of = np.asarray(mesh.cell_data_dict["thickness"]["triangle"]).reshape(-1)
    for i, name in enumerate(order):
        ref = parts[name]
        mine = part_of == i
        if len(ref["triangles"]):
            check(bool(np.all(fault_of[mine] == faults.index(ref["fault"]))), f"vtk {name}: fault index")
            check(bool(np.all(thick_of[mine] == ref["thickness"])), f"vtk {name}: thickness")
        check_part("vtk", name, ref, mesh.points, tris[mine], origin)


def check_obj(path, origin, parts, faults_rgb):
    scene = trimesh.load(
        path, force="scene", process=False, maintain_order=True, split_objects=True, group_material=False
    )
    geometry = scene.geometry
    for name, ref in parts.items():
        if not len(ref["triangles"]):
            continue
        g = geometry.get(name)
        check(g is not None, f"obj {name}: present")
        if g is None:
            continue
        check(g.visual.material.name == ref["fault"], f"obj {name}: its fault's material")
        if ref["thickness"] > 0:
            check(bool(g.is_watertight and g.is_winding_consistent and g.volume > 0), f"obj {name}: closed, outward")
        check_part("obj", name, ref, g.vertices, g.faces, origin)
    check(len(geometry) == sum(1 for p in parts.values() if len(p["triangles"])), "obj: no other objects")


def check_glb_trimesh(path, parts, lines):
    """The glb as trimesh reads it, the way scripts/part-overlaps loads it
    (primitives merged per mesh): every part a mesh of its triangles, every
    intersection line a path through its points in order (trimesh reads a
    LINES primitive as one polyline through its vertices)."""
    scene = trimesh.load(path, force="scene", process=False, merge_primitives=True)
    geometry = {node: scene.geometry[scene.graph[node][1]] for node in scene.graph.nodes_geometry}
    for name, ref in parts.items():
        if not len(ref["triangles"]):
            continue
        g = geometry.get(name)
        check(isinstance(g, trimesh.Trimesh) and len(g.faces) == len(ref["triangles"]), f"glb/trimesh {name}: its triangles")
    paths = [g for g in geometry.values() if isinstance(g, trimesh.path.Path3D)]
    check(len(paths) == len(lines), f"glb/trimesh: one path per line ({len(paths)} for {len(lines)})")
    names = Counter(line_name(l) for l in lines)
    for line in lines:
        name = line_name(line)
        if names[name] > 1:
            continue  # trimesh renames repeated node names
        g = geometry.get(name)
        ok = isinstance(g, trimesh.path.Path3D) and np.array_equal(g.vertices, line["positions"].astype(np.float64))
        check(ok, f"glb/trimesh line {name}: a path through its points")


def check_dxf(path, origin, parts, faults, profiles, lines, tolerance):
    doc = ezdxf.readfile(path)
    msp = doc.modelspace()
    layers = {layer.dxf.name for layer in doc.layers}
    for fault in faults:
        check(fault in layers, f"dxf: layer {fault}")
        faces = msp.query(f'3DFACE[layer=="{fault}"]')
        corners = np.array([[list(f.dxf.vtx0), list(f.dxf.vtx1), list(f.dxf.vtx2)] for f in faces]).reshape(-1, 3)
        mine = [p for p in parts.values() if p["fault"] == fault]
        check(len(faces) == sum(len(p["triangles"]) for p in mine), f"dxf {fault}: one 3DFACE per triangle")
        glb = np.concatenate([p["positions"] for p in mine]) if mine else np.zeros((0, 3), np.float32)
        check(same_vertices(corners, glb, origin), f"dxf {fault}: corners where the glb has them")
    for line in lines:
        check(line["layer"] in layers, f"dxf: layer {line['layer']}")
    for layer in sorted({l["layer"] for l in lines}):
        mine = [l for l in lines if l["layer"] == layer]
        found = list(msp.query(f'POLYLINE[layer=="{layer}"]'))
        check(len(found) == len(mine), f"dxf {layer}: one polyline per glb line")
        for e, line in zip(found, mine):
            points = [list(v.dxf.location) for v in e.vertices]
            if e.is_closed and points:
                points.append(points[0])
            check_line("dxf", line, points, origin, tolerance)
    for name, plane in profiles.items():
        lines = [e for e in msp.query("POLYLINE") if e.dxf.layer.endswith("-" + name) and e.dxf.layer.count("-") == 1]
        check(len(lines) > 0, f"dxf profile {name}: outlines")
        points = np.array([list(v.dxf.location) for e in lines for v in e.vertices]).reshape(-1, 3)
        check(bool(np.all(plane(points) < 0.01)), f"dxf profile {name}: outlines on the plane")


def profile_planes(manifest_text):
    """Each profile's distance-from-plane function, from the manifest."""
    planes = {}
    for name, plane in re.findall(r'name: "([^"]+)",\s*plane: "([^"]+)"', manifest_text):
        if plane.startswith("elevation"):
            z = float(plane.split()[1])
            planes[name] = lambda p, z=z: np.abs(p[:, 2] - z)
        else:
            x0, y0, x1, y1 = map(float, re.findall(r"-?[\d.]+", plane))
            d = np.array([x1 - x0, y1 - y0]) / np.hypot(x1 - x0, y1 - y0)
            planes[name] = lambda p, a=np.array([x0, y0]), d=d: np.abs(
                (p[:, 0] - a[0]) * d[1] - (p[:, 1] - a[1]) * d[0]
            )
    return planes


def main(argv):
    out = Path(argv[1])
    for stem in argv[2:]:
        origin, parts, order, extras = read_glb(out / f"{stem}.glb")
        manifest = (out / f"{stem}.manifest.ron").read_text()
        faults, units, lines = extras["order"], extras["units"], extras["lines"]
        tol = extras["tolerance"]
        before = dict(RESULTS)
        check_glb_trimesh(out / f"{stem}.glb", parts, lines)
        check_tsurf(out / f"{stem}.ts", origin, parts, units, lines, tol)
        check_vtk(out / f"{stem}.vtk", origin, parts, order, faults, lines, tol)
        check_obj(out / f"{stem}.obj", origin, parts, faults)
        check_dxf(out / f"{stem}.dxf", origin, parts, faults, profile_planes(manifest), lines, tol)
        manifest_lengths = [float(x) for x in re.findall(r"wall: (?:Some\(\"[fh]w\"\)|None),\s*points: \d+,\s*length: ([-\d.]+)", manifest)]
        check(len(manifest_lengths) == len(lines) and all(
            abs(m - l["length"]) <= tol for m, l in zip(manifest_lengths, lines)), "manifest: every line with its length")
        print(f"{stem}: {RESULTS['passed'] - before['passed']} checks passed, "
              f"{RESULTS['failed'] - before['failed']} failed ({len(parts)} parts)")
    print(f"{RESULTS['passed']} passed, {RESULTS['failed']} failed")
    return 1 if RESULTS["failed"] else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
