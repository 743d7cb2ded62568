use eells::{manifold::Sphere, Grid, Problem};
fn main() {
    let y = [0.0, 0.6, -0.8];
    let spline = Problem::new(Grid::rectangle([0.0, 0.0], [1.0, 1.0], [9, 7]).unwrap(), Sphere::new(2))
        .sample([0.3, 0.6], y)
        .fit()
        .unwrap();
    println!("{:?}", spline.report());
    println!("{:?}", &spline.grid_values()[..12]);
}
