//! The final validity check's measures: overlap volume, depth and contact
//! area of two closed parts against closed forms, the f32 weld report and
//! its repair, and the built examples against the overlaps an exact mesh
//! boolean (manifold3d, `../shared/tools/part-overlaps`) found on them.

mod common;

use faultline::construct::{construct, network::Network, ConstructOptions};
use faultline::geometry::bvh::Bvh;
use faultline::geometry::mesh::TriMesh;
use faultline::geometry::overlap::{
    in_sweep, measure, measured_parts, overlapping_parts, part_pairs, Prepared, Solid,
};
use faultline::geometry::weld::{f32_report, repair_for_f32};

type P = [f64; 3];

/// The hexahedron `o + i/n u + j/n v + k/n w` (i, j, k in 0..=n; u, v, w
/// right-handed), each face an n x n grid of quads, outward. Every lattice
/// point is computed once, so shared edges weld exactly.
fn hexahedron(o: P, u: P, v: P, w: P, n: usize) -> TriMesh {
    let mut index = std::collections::BTreeMap::new();
    let mut mesh = TriMesh::default();
    let mut at = |ijk: [usize; 3], mesh: &mut TriMesh| -> u32 {
        *index.entry(ijk).or_insert_with(|| {
            let s = ijk.map(|x| x as f64 / n as f64);
            let p = [0, 1, 2].map(|k| o[k] + s[0] * u[k] + s[1] * v[k] + s[2] * w[k]);
            mesh.positions.push(p);
            mesh.normals.push([0.0, 0.0, 1.0]);
            (mesh.positions.len() - 1) as u32
        })
    };
    // Each face: the fixed axis, two running axes (a, b) with a x b
    // outward, and whether it is the high side.
    let faces = [
        (2, 1, 0, 0),
        (2, 0, 1, 1),
        (0, 2, 1, 0),
        (0, 1, 2, 1),
        (1, 0, 2, 0),
        (1, 2, 0, 1),
    ];
    for (fixed, a, b, high) in faces {
        for i in 0..n {
            for j in 0..n {
                let corner = |di: usize, dj: usize| {
                    let mut ijk = [0; 3];
                    ijk[fixed] = high * n;
                    ijk[a] = i + di;
                    ijk[b] = j + dj;
                    ijk
                };
                let q = [corner(0, 0), corner(1, 0), corner(1, 1), corner(0, 1)]
                    .map(|c| at(c, &mut mesh));
                mesh.triangles.push([q[0], q[1], q[2]]);
                mesh.triangles.push([q[0], q[2], q[3]]);
            }
        }
    }
    mesh
}

fn cuboid(lo: P, hi: P, n: usize) -> TriMesh {
    let d = [0, 1, 2].map(|k| hi[k] - lo[k]);
    hexahedron(lo, [d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]], n)
}

fn shifted(p: P, by: P) -> P {
    [p[0] + by[0], p[1] + by[1], p[2] + by[2]]
}

fn close(a: f64, b: f64, rel: f64) -> bool {
    (a - b).abs() <= rel * b.abs().max(1e-300)
}

#[test]
fn the_hexahedra_are_closed_and_outward() {
    for n in [1, 2, 3] {
        let m = cuboid([0.0; 3], [1.0, 2.0, 3.0], n);
        assert!(m.topology().is_closed_manifold(), "n = {n}");
        assert!(close(m.volume(), 6.0, 1e-12), "n = {n}: {}", m.volume());
    }
}

/// Two boxes overlapping by a known box [1.5, 2] x [1, 2] x [0.5, 2]: the
/// volume is exact, the depth is its smallest side, the contact area half
/// its surface; at world coordinates too, and with different grids.
#[test]
fn boxes_overlapping_by_a_known_box() {
    for (offset, na, nb) in [
        ([0.0; 3], 1, 1),
        ([0.0; 3], 3, 2),
        ([4.0e5, 2.5e6, 120.0], 2, 5),
    ] {
        let a = cuboid(offset, shifted([2.0; 3], offset), na);
        let b = cuboid(
            shifted([1.5, 1.0, 0.5], offset),
            shifted([4.0; 3], offset),
            nb,
        );
        let (sa, sb) = (Solid::new(&a).unwrap(), Solid::new(&b).unwrap());
        for o in [measure(&sa, &sb), measure(&sb, &sa)] {
            assert!(close(o.volume, 0.75, 1e-9), "{offset:?} {na} {nb}: {o:?}");
            assert!(close(o.depth, 0.5, 1e-9), "{o:?}");
            assert!(close(o.contact_area, 2.75, 1e-9), "{o:?}");
            let local = [0, 1, 2].map(|k| o.at[k] - offset[k]);
            assert!(
                (0..3).all(|k| local[k] >= [1.5, 1.0, 0.5][k] - 1e-9 && local[k] <= 2.0 + 1e-9),
                "the deepest point {local:?} lies in the overlap"
            );
            assert!(o.exceeds(1e-3));
        }
    }
}

/// Boxes sharing a face: no volume, contact the face; within the tolerance
/// when one reaches 1e-6 into the other.
#[test]
fn touching_boxes_share_a_face_and_no_volume() {
    let a = cuboid([0.0; 3], [1.0; 3], 2);
    for (x, volume) in [(1.0, 0.0), (1.0 - 1e-6, 1e-6)] {
        let b = cuboid([x, 0.0, 0.0], [2.0, 1.0, 1.0], 3);
        let o = measure(&Solid::new(&a).unwrap(), &Solid::new(&b).unwrap());
        assert!((o.volume - volume).abs() <= 1e-12, "{o:?}");
        assert!(close(o.contact_area, 1.0, 1e-5), "{o:?}");
        assert!(o.depth <= 1e-6 + 1e-12, "{o:?}");
        assert!(!o.exceeds(1e-3), "{o:?}");
    }
    // Apart by a gap: nothing at all.
    let b = cuboid([1.1, 0.0, 0.0], [2.0, 1.0, 1.0], 1);
    let o = measure(&Solid::new(&a).unwrap(), &Solid::new(&b).unwrap());
    assert_eq!((o.volume, o.contact_area, o.depth), (0.0, 0.0, 0.0));
}

/// A box wholly inside another: the volume is the inner box's; its surface
/// is all contact; its corners are 1 from the outer surface and no point of
/// it more than 1.5.
#[test]
fn nested_boxes() {
    let outer = cuboid([0.0; 3], [4.0; 3], 2);
    let inner = cuboid([1.0; 3], [2.0, 3.0, 1.5], 1);
    let o = measure(&Solid::new(&outer).unwrap(), &Solid::new(&inner).unwrap());
    assert!(close(o.volume, 1.0, 1e-12), "{o:?}");
    assert!(close(o.contact_area, 3.5, 1e-12), "{o:?}");
    assert!(o.depth >= 1.0 - 1e-12 && o.depth <= 1.5, "{o:?}");
    // Sharing a face, facing the same way: counted once.
    let flush = cuboid([1.0, 1.0, 0.0], [2.0, 3.0, 1.5], 2);
    let o = measure(&Solid::new(&outer).unwrap(), &Solid::new(&flush).unwrap());
    assert!(close(o.volume, 3.0, 1e-12), "{o:?}");
    let o = measure(&Solid::new(&flush).unwrap(), &Solid::new(&outer).unwrap());
    assert!(close(o.volume, 3.0, 1e-12), "{o:?}");
}

/// A flat slab and one tilted by 35 degrees about x, both long enough to
/// cross completely: they share a prism of length 10 whose section is a
/// parallelogram of area 1 x 1 / sin 35.
#[test]
fn slabs_crossing_at_an_angle() {
    let a = cuboid([-5.0, -5.0, -0.5], [5.0, 5.0, 0.5], 4);
    let t = 35f64.to_radians();
    let (c, s) = (t.cos(), t.sin());
    let (u, v, w) = ([12.0, 0.0, 0.0], [0.0, 8.0 * c, 8.0 * s], [0.0, -s, c]);
    let o = [0, 1, 2].map(|k| -(u[k] + v[k] + w[k]) / 2.0);
    let b = hexahedron(o, u, v, w, 3);
    assert!(close(b.volume(), 96.0, 1e-9));
    let m = measure(&Solid::new(&a).unwrap(), &Solid::new(&b).unwrap());
    assert!(close(m.volume, 10.0 / s, 1e-9), "{m:?} vs {}", 10.0 / s);
    assert!(m.depth > 0.3 && m.depth <= 1.0 / s, "{m:?}");
}

fn tetrahedron(o: P, size: f64) -> TriMesh {
    let p = [
        [0.0; 3],
        [size, 0.0, 0.0],
        [0.0, size, 0.0],
        [0.0, 0.0, size],
    ]
    .map(|q| shifted(q, o));
    TriMesh {
        positions: p.to_vec(),
        normals: vec![[0.0, 0.0, 1.0]; 4],
        triangles: vec![[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]],
    }
}

/// Corner tetrahedra of size 2, one moved by (0.5, 0.5, 0.5): they share the
/// corner tetrahedron of size 0.5; the moved one's corner is 0.5 / sqrt 3
/// from the other's slanted face.
#[test]
fn a_tetrahedron_pair() {
    let a = tetrahedron([0.0; 3], 2.0);
    let b = tetrahedron([0.5; 3], 2.0);
    assert!(close(a.volume(), 8.0 / 6.0, 1e-12));
    let o = measure(&Solid::new(&a).unwrap(), &Solid::new(&b).unwrap());
    assert!(close(o.volume, 0.125 / 6.0, 1e-12), "{o:?}");
    assert!(close(o.depth, 0.5 / 3f64.sqrt(), 1e-12), "{o:?}");
    assert!(
        close(o.at[0], 0.5, 1e-12) && close(o.at[2], 0.5, 1e-12),
        "{o:?}"
    );
}

/// A mesh with a hole has no inside: it is refused, and the network check
/// names it and measures the rest.
#[test]
fn a_mesh_with_a_hole_is_refused() {
    let mut open = cuboid([0.0; 3], [1.0; 3], 2);
    open.triangles.pop();
    let err = Solid::new(&open).unwrap_err();
    assert_eq!(
        err.boundary_edges,
        open.topology().boundary_edges,
        "{err:?}"
    );
    assert_eq!(err.boundary_edges, 3);
    let (a, b) = (cuboid([0.5; 3], [2.0; 3], 1), cuboid([1.5; 3], [3.0; 3], 1));
    let found = overlapping_parts(&[(0, &open), (1, &a), (2, &b)], 1e-3);
    assert_eq!(found.not_closed.len(), 1);
    assert_eq!(found.not_closed[0].0, 0);
    assert_eq!(
        found.candidate_pairs, 2,
        "the open box does not reach the third"
    );
    assert_eq!(found.overlaps.len(), 1);
    assert_eq!((found.overlaps[0].a, found.overlaps[0].b), (1, 2));
    assert!(close(found.overlaps[0].overlap.volume, 0.125, 1e-12));
}

/// Parts of one fault are never compared; the order of the result does not
/// depend on the order of the parts.
#[test]
fn the_network_check_compares_different_faults_only_and_sorts() {
    let m = [
        cuboid([0.0; 3], [2.0; 3], 1),
        cuboid([1.0; 3], [3.0; 3], 1),
        cuboid([1.5; 3], [4.0; 3], 2),
        cuboid([10.0; 3], [11.0; 3], 1),
    ];
    let parts: Vec<(usize, &TriMesh)> = vec![(7, &m[0]), (7, &m[1]), (8, &m[2]), (9, &m[3])];
    let found = overlapping_parts(&parts, 1e-3);
    let pairs: Vec<(usize, usize, f64)> = found
        .overlaps
        .iter()
        .map(|o| (o.a, o.b, o.overlap.volume))
        .collect();
    assert_eq!(pairs.len(), 2, "{pairs:?}");
    assert_eq!((pairs[0].0, pairs[0].1), (1, 2));
    assert!(close(pairs[0].2, 1.5f64.powi(3), 1e-12));
    assert_eq!((pairs[1].0, pairs[1].1), (0, 2));
    assert!(close(pairs[1].2, 0.125, 1e-12));
    let reversed: Vec<(usize, &TriMesh)> = parts.iter().rev().copied().collect();
    let again = overlapping_parts(&reversed, 1e-3);
    let back: Vec<(usize, usize)> = again.overlaps.iter().map(|o| (3 - o.b, 3 - o.a)).collect();
    assert_eq!(back, vec![(1, 2), (0, 2)]);
}

/// The network check prepares each part once and shares its tree and links
/// between its pairs: measured that way, the overlaps are the ones each
/// pair's own solids give (same volumes, depths, places, bit for bit), and
/// the parts measured are exactly those whose box meets a part of another
/// fault.
#[test]
fn shared_trees_measure_the_same_overlaps() {
    let m = [
        cuboid([0.0; 3], [2.0; 3], 3),
        cuboid([1.0, 0.5, 0.25], [3.0, 2.5, 1.75], 4),
        cuboid([1.5; 3], [4.0; 3], 2),
        cuboid([1.2, 1.2, 0.5], [1.8, 1.8, 1.5], 1),
        cuboid([10.0; 3], [11.0; 3], 1),
    ];
    let parts: Vec<(usize, &TriMesh)> =
        vec![(1, &m[0]), (2, &m[1]), (3, &m[2]), (1, &m[3]), (4, &m[4])];
    let wanted = measured_parts(&parts);
    assert_eq!(wanted, vec![true, true, true, true, false]);
    let found = overlapping_parts(&parts, 1e-3);
    for o in &found.overlaps {
        let own = measure(
            &Solid::new(parts[o.a].1).unwrap(),
            &Solid::new(parts[o.b].1).unwrap(),
        );
        assert_eq!(o.overlap, own, "{o:?}");
    }
    let prepared: Vec<Prepared> = m.iter().map(|mesh| Prepared::new(mesh, true)).collect();
    for &(i, j) in &part_pairs(&parts) {
        let shared = |k: usize| prepared[k].solid(parts[k].1).unwrap().unwrap();
        let own = |k: usize| Solid::new(parts[k].1).unwrap();
        assert_eq!(measure(&shared(i), &shared(j)), measure(&own(i), &own(j)));
        assert_eq!(prepared[i].tree, Bvh::new(parts[i].1));
    }
    // Parts 0 and 1 share the box [1,2] x [0.5,2] x [0.25,1.75]: 2.25.
    let first = found
        .overlaps
        .iter()
        .find(|o| (o.a, o.b) == (0, 1))
        .unwrap();
    assert!(close(first.overlap.volume, 2.25, 1e-12), "{first:?}");
    // Part 3 lies inside part 1 of another fault, wholly: its own volume.
    let inner = found
        .overlaps
        .iter()
        .find(|o| (o.a, o.b) == (1, 3))
        .unwrap();
    assert!(close(inner.overlap.volume, 0.36, 1e-12), "{inner:?}");
    assert!(
        !found.overlaps.iter().any(|o| (o.a, o.b) == (0, 3)),
        "one fault"
    );
}

/// A row of 300 unit boxes along x, each running 0.25 into the next (of
/// another fault): every one of the 299 overlaps is found with its volume,
/// in order, while the sweep holds a few batches' parts at a time, not the
/// row (the trees of a whole network were most of a large build's peak).
#[test]
fn the_sweep_holds_a_front_of_parts_not_the_network() {
    let n = 300;
    let m: Vec<TriMesh> = (0..n)
        .map(|i| {
            let x = 0.75 * i as f64;
            cuboid([x, 0.0, 0.0], [x + 1.0, 1.0, 1.0], 1)
        })
        .collect();
    // Declared in a shuffled order: the sweep orders by position.
    let mut order: Vec<usize> = (0..n).collect();
    let mut rng = common::xorshift::Rng(7);
    for i in (1..n).rev() {
        order.swap(i, rng.below(i + 1));
    }
    let parts: Vec<(usize, &TriMesh)> = order.iter().map(|&i| (i, &m[i])).collect();
    let found = overlapping_parts(&parts, 1e-3);
    assert_eq!(found.candidate_pairs, n - 1);
    assert_eq!(found.overlaps.len(), n - 1);
    for o in &found.overlaps {
        assert_eq!(order[o.a].abs_diff(order[o.b]), 1, "{o:?}");
        assert!(close(o.overlap.volume, 0.25, 1e-12), "{o:?}");
    }
    let pairs = part_pairs(&parts);
    let needs: Vec<[usize; 2]> = pairs.iter().map(|&(i, j)| [i, j]).collect();
    let lo_x: Vec<f64> = parts.iter().map(|(_, mesh)| mesh.positions[0][0]).collect();
    let held = std::sync::atomic::AtomicUsize::new(0);
    let swept = in_sweep(
        &needs,
        &lo_x,
        |i| {
            held.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            Prepared::new(parts[i].1, true)
        },
        |k, live| {
            let [i, j] = needs[k];
            let solid = |p: usize| {
                live[p]
                    .as_ref()
                    .unwrap()
                    .solid(parts[p].1)
                    .unwrap()
                    .unwrap()
            };
            measure(&solid(i), &solid(j)).volume
        },
        |_, _| None::<()>,
    );
    assert_eq!(held.into_inner(), n, "each part prepared once");
    assert!(swept.most_held <= 2 * 66, "{} of {n} held", swept.most_held);
    assert!(swept.results.iter().all(|&v| close(v, 0.25, 1e-12)));
}

/// A box far from the origin whose top face has an extra vertex 1e-9 from
/// corner 4, or 1e-9 off the middle of edge 4-5 (with a sliver filling the
/// gap): closed in f64, not in f32. The repair closes it.
#[test]
fn the_f32_weld_report_and_its_repair() {
    let o = [4.0e5, 2.5e6, 100.0];
    for (m_off, bad_edges, zero) in [([1e-9, 1e-9, 1.0], 2, 2), ([0.5, 1e-9, 1.0], 0, 1)] {
        let mut mesh = cuboid(o, shifted([1.0; 3], o), 1);
        let corner = |p: P| {
            mesh.positions
                .iter()
                .position(|q| *q == shifted(p, o))
                .unwrap() as u32
        };
        let (v4, v5, v6, v7) = (
            corner([0.0, 0.0, 1.0]),
            corner([1.0, 0.0, 1.0]),
            corner([0.0, 1.0, 1.0]),
            corner([1.0, 1.0, 1.0]),
        );
        let (c0, c1) = (corner([0.0; 3]), corner([1.0, 0.0, 0.0]));
        let top = |t: &[u32; 3]| t.iter().all(|&v| [v4, v5, v6, v7].contains(&v));
        mesh.triangles.retain(|t| !top(t));
        mesh.positions.push(shifted(m_off, o));
        mesh.normals.push([0.0, 0.0, 1.0]);
        let m = (mesh.positions.len() - 1) as u32;
        if m_off[0] < 0.1 {
            // m inside the top face next to corner 4: a fan around it.
            mesh.triangles
                .extend([[m, v4, v5], [m, v5, v7], [m, v7, v6], [m, v6, v4]]);
        } else {
            // m just inside the top face off edge 4-5, and the sliver 4 5 m.
            mesh.triangles
                .extend([[v4, m, v6], [m, v5, v7], [m, v7, v6], [v4, v5, m]]);
        }
        assert!(mesh.topology_welded().boundary_edges == 0, "closed in f64");
        assert!(mesh.topology_welded().non_manifold_edges == 0);
        let _ = (c0, c1);
        let report = f32_report(&mesh, [0.0; 3]);
        assert_eq!(report.bad_edges.len(), bad_edges, "{report:?}");
        assert_eq!(report.zero_area.len(), zero, "{report:?}");
        assert!(!report.is_closed_manifold());
        for z in &report.zero_area {
            assert!(
                (0..3).all(|k| (z.at[k] - o[k]).abs() <= 1.0 + 1e-6),
                "located: {z:?}"
            );
        }
        // Close to the origin f32 has the digits: the same mesh is fine.
        let local = f32_report(&mesh, o);
        assert!(local.bad_edges.is_empty() || m_off[0] < 0.1, "{local:?}");
        let fixed = repair_for_f32(&mesh, [0.0; 3]);
        let after = f32_report(&fixed, [0.0; 3]);
        assert!(after.is_closed_manifold(), "{after:?}");
        assert!(fixed.topology_welded().boundary_edges == 0);
        assert!(close(fixed.volume(), 1.0, 1e-6), "{}", fixed.volume());
        assert_eq!(fixed.positions.len(), fixed.normals.len());
    }
}

fn built(name: &str) -> Network {
    let src = std::fs::read_to_string(common::example(&format!("{name}.fault"))).unwrap();
    let (checked, diags) = faultline::check(&src);
    let checked = checked.unwrap_or_else(|| panic!("model has errors: {diags:#?}"));
    construct(&checked, &ConstructOptions::default())
        .unwrap_or_else(|d| panic!("build failed: {d:#?}"))
        .network
}

/// `(part, part, volume)` of every overlap `part-overlaps` (trimesh and
/// manifold3d, exact mesh booleans on the glb's f32 positions) reported on
/// an example as built by its branch (issue 12): tests/data/part-overlaps/.
fn reported_overlaps(name: &str) -> Vec<(String, String, f64)> {
    let path = format!(
        "{}/tests/data/part-overlaps/{name}.txt",
        env!("CARGO_MANIFEST_DIR")
    );
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .filter_map(|l| l.strip_prefix("overlap: "))
        .map(|l| {
            let (pair, rest) = l.split_once(": ").unwrap();
            let (a, b) = pair.split_once(" and ").unwrap();
            let volume = rest.split_whitespace().next().unwrap().parse().unwrap();
            (a.to_string(), b.to_string(), volume)
        })
        .collect()
}

/// The parts with thickness, as the check takes them (fault by name).
fn solid_parts(net: &Network) -> Vec<(usize, &TriMesh)> {
    net.parts
        .iter()
        .filter(|p| p.thickness > 0.0)
        .map(|p| {
            (
                net.order.iter().position(|f| *f == p.fault).unwrap(),
                &p.mesh,
            )
        })
        .collect()
}

/// The check agrees with the independent boolean on the examples as built
/// (the overlaps their relations leave, see tests/data/examples-open):
/// every pair it reported has the same volume here within 5 % (or 0.01
/// model units^3: the glb is f32; all but one agree within 1 %), and the
/// check names it unless it is within the
/// tolerance (volume at most the tolerance times the contact area: the
/// boolean counts anything over 1e-4 of the smaller part).
fn agrees_with_the_boolean(name: &str, expected: usize, named: usize) {
    let net = built(name);
    let tolerance = net.info.tolerance;
    let solid: Vec<&faultline::construct::network::Part> =
        net.parts.iter().filter(|p| p.thickness > 0.0).collect();
    let found = overlapping_parts(&solid_parts(&net), tolerance);
    assert!(
        found.not_closed.is_empty(),
        "{name}: {:?}",
        found.not_closed
    );
    let reported = reported_overlaps(name);
    assert_eq!(reported.len(), expected, "{name}");
    let mut hits = 0;
    for (a, b, volume) in reported {
        let at = |n: &str| solid.iter().position(|p| p.name == n).unwrap();
        let (ia, ib) = (at(&a).min(at(&b)), at(&a).max(at(&b)));
        let o = measure(
            &Solid::new(&solid[ia].mesh).unwrap(),
            &Solid::new(&solid[ib].mesh).unwrap(),
        );
        assert!(
            (o.volume - volume).abs() <= 0.05 * volume + 0.01,
            "{name}: {a} and {b}: {o:?} here, {volume} by the boolean"
        );
        let hit = found.overlaps.iter().find(|x| (x.a, x.b) == (ia, ib));
        match hit {
            Some(h) => {
                assert_eq!(h.overlap, o);
                hits += 1;
            }
            None => assert!(!o.exceeds(tolerance), "{name}: {a} and {b}: {o:?}"),
        }
    }
    assert!(hits >= named, "{name}: {hits} of the boolean's pairs named");
}

#[test]
fn the_check_agrees_with_an_exact_boolean_on_the_paper_network() {
    agrees_with_the_boolean("paper-network", 0, 0);
}

/// About a minute in a debug build (the check over its 200-odd parts).
#[test]
#[ignore = "slow in debug: run with --release --ignored"]
fn the_check_agrees_with_an_exact_boolean_on_the_powerhouse() {
    // Of the boolean's two pairs, f107/f108 exceeds the tolerance and is
    // found here; f101/f102 is a film under the tolerance times its contact
    // area, named by its W0720 through the share floor (validity::SHARE_FLOOR;
    // tests/data/examples-open/powerhouse.txt lists it).
    agrees_with_the_boolean("powerhouse", 2, 1);
}

/// Every part of the powerhouse is closed once f32, as built: the
/// construction repairs the one that was not (`f153[f167:hw]`: part-overlaps
/// counted 4 edges not shared by exactly 2 triangles and 6 zero-area
/// triangles before the repair), and the manifest's validity section counts
/// them all; repairing a part again changes its volume by nothing that shows.
#[test]
fn the_f32_report_on_the_powerhouse() {
    let net = built("powerhouse");
    let origin = net.info.origin;
    let mut solid = 0;
    for part in net.parts.iter().filter(|p| p.thickness > 0.0) {
        solid += 1;
        let report = f32_report(&part.mesh, origin);
        assert!(report.is_closed_manifold(), "{}: {report:?}", part.name);
        if part.name == "f153[f167:hw]" {
            let again = repair_for_f32(&part.mesh, origin);
            assert!(f32_report(&again, origin).is_closed_manifold());
            let (v0, v1) = (part.mesh.volume(), again.volume());
            assert!((v0 - v1).abs() <= 1e-6 * v0, "{v0} -> {v1}");
        }
    }
    let v = net.validity.as_ref().expect("built by the construction");
    assert_eq!(v.closed_in_f32, solid);
    assert!(v.open_in_f32.is_empty(), "{:?}", v.open_in_f32);
}
