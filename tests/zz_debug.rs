mod common;
use common::measure::*;
use common::vec3::*;

#[test]
fn dbg() {
    let g = std::fs::read("/tmp/meas-out/paper-network.glb").unwrap();
    let scene = read_glb(&g);
    let ys: Vec<&Part> = scene.parts.iter().filter(|p| p.fault == "f45").collect();
    let surf = Surface::new(ys.iter().copied(), 3.0);
    for p in scene.parts.iter().filter(|p| p.fault == "f304") {
        let mut hist = [0usize; 8];
        let mut best = f64::INFINITY;
        let mut bestcos = 0.0;
        for (v, q) in p.local.iter().enumerate() {
            if let Some((d, n)) = surf.nearest(q.map(f64::from)) {
                let c = dot(p.normals[v].map(f64::from), n).abs();
                let k = if d < 1e-4 {0} else if d < 1e-3 {1} else if d < 1e-2 {2} else if d < 5e-2 {3} else if d < 0.2 {4} else if d < 1.0 {5} else {6};
                hist[k] += 1;
                if d < best { best = d; bestcos = c; }
            }
        }
        println!("{} hist {:?} best {best:.3e} cos {bestcos:.6}", p.name, hist);
    }
}
