use eells::{manifold::Sphere, Grid, Problem, SolverOptions, StepModel};
fn main() {
    let n = 31;
    let g = Grid::rectangle([0.0, 0.0], [1.0, 1.0], [n, n]).unwrap();
    let s = 0.5f64.sqrt();
    for step in [StepModel::Newton, StepModel::GaussNewton, StepModel::PaperFrozenProjector] {
        let t = std::time::Instant::now();
        let sp = Problem::new(g.clone(), Sphere::new(2))
            .weight(1e4)
            .sample([0.2, 0.2], [1.0, 0.0, 0.0])
            .sample([0.8, 0.2], [0.0, 1.0, 0.0])
            .sample([0.2, 0.8], [0.0, 0.0, 1.0])
            .sample([0.8, 0.8], [-s, 0.0, s])
            .options(SolverOptions { step, max_iterations: 200, ..Default::default() })
            .fit()
            .unwrap();
        let r = sp.report();
        println!("{step:?}: it {} free {} E {:.12} misfit {:.3e} obj {:.12} conv {} stop {:?} |g| {:.3e} {:?}", r.iterations, r.free_iterations, r.energy, r.misfit, r.objective, r.converged, r.stop, r.gradient_norm, t.elapsed());
        for h in r.history.iter().take(8) { println!("   {:?}", h); }
    }
}
