use eells::manifold::{Manifold, SmoothMeshSurface};
fn main() {
    let args: Vec<String> = std::env::args().collect();
    let mesh = eells::TriangleMesh::read(std::path::Path::new(&args[1])).unwrap();
    let m = SmoothMeshSurface::new(mesh).unwrap();
    let text = std::fs::read_to_string(&args[2]).unwrap();
    for line in text.lines() {
        let f: Vec<f64> = line.split(',').filter_map(|t| t.trim().parse().ok()).collect();
        if f.len() < 5 { continue; }
        let z = [f[2], f[3], f[4]];
        let (x, n) = m.closest_point(z);
        let mut y = [0.0; 3];
        m.project(&x, &mut y);
        let d = |a: [f64; 3], b: [f64; 3]| ((a[0]-b[0]).powi(2)+(a[1]-b[1]).powi(2)+(a[2]-b[2]).powi(2)).sqrt();
        println!("z {z:?} -> x {x:?} |z-x| {:.3e}, |x-π(x)| {:.3e}, n {n:?}", d(z, x), d(x, y));
    }
    println!("failures {} tau {:?} boundary edges {}", m.projection_failures(), m.boundary_level(), m.mesh().cleanup().boundary_edges);
}
