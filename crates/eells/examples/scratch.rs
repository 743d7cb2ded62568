use eells::{manifold::SO3, Grid, Problem, SolverOptions, StepModel};
use nalgebra::{Rotation3, Vector3};
fn main() {
    for deg in [90.0, 150.0, 170.0, 179.0, 179.9f64] {
      for step in [StepModel::Newton, StepModel::GaussNewton] {
        let a = Rotation3::identity();
        let b = Rotation3::from_scaled_axis(Vector3::new(0.0, 0.0, deg.to_radians()));
        let s = Problem::new(Grid::interval(0.0, 1.0, 41).unwrap(), SO3::new()).weight(1e4)
            .sample([0.25], SO3::from_rotation(&a)).sample([0.75], SO3::from_rotation(&b))
            .options(SolverOptions{step, init: if std::env::var("HOMO").is_ok() { eells::Init::Homotopy{stages: 4, mu0: 1e-4} } else { eells::Init::Auto }, ..Default::default()}).fit().unwrap();
        let r = s.report();
        println!("{deg} {step:?}: it {} conv {} obj {:.4e} first steps {:?}", r.iterations, r.converged, r.objective, r.history.iter().take(6).map(|h| (h.step_length, h.max_change, h.newton)).collect::<Vec<_>>());
      }
    }
}
