//! Print the solver report (history, timings) of one benchmark problem:
//! `cargo run --release -p eells-apps --example profile_fit -- square 52` (or `hue W H DATA`, `line N`).
//! Environment: RUNS=N (prints the fastest), FREE=1 (`Init::FreeSolution`), ALWAYS=1 (`FactorReuse::Always`), DIRECT=1
//! (`FactorReuse::Never`), SOLVER=direct|ambient|multigrid (`LinearSolver`, default `Auto`),
//! LOGMAP=1 (`Differences::LogMap`).
use eells_apps::datasets::problems;
use std::time::Instant;

fn main() {
    let a: Vec<String> = std::env::args().skip(1).collect();
    let num = |i: usize| a[i].parse::<usize>().expect("a number");
    let mut p = match a[0].as_str() {
        "line" => problems::line(num(1)),
        "square" => problems::square(num(1)),
        "hue" => problems::hue(num(1), num(2), num(3)),
        other => panic!("unknown problem {other}"),
    };
    if std::env::var_os("LOGMAP").is_some() {
        p = p.differences(eells::Differences::LogMap);
    }
    let mut options = eells::SolverOptions::default();
    if std::env::var_os("ALWAYS").is_some() {
        options.advanced.reuse_factorisation = eells::FactorReuse::Always;
    }
    if std::env::var_os("FREE").is_some() {
        // the free-solution start instead of the coarse-to-fine one
        options.init = eells::Init::FreeSolution;
    }
    if std::env::var_os("DIRECT").is_some() {
        options.advanced.reuse_factorisation = eells::FactorReuse::Never;
    }
    if let Ok(name) = std::env::var("SOLVER") {
        let linear_solver = match name.as_str() {
            "direct" => eells::solver::LinearSolver::Direct,
            "ambient" => eells::solver::LinearSolver::Ambient,
            "multigrid" => eells::solver::LinearSolver::Multigrid(Default::default()),
            other => panic!("unknown solver {other}"),
        };
        options.advanced.linear_solver = linear_solver;
    }
    p = p.options(options);
    let runs: usize = std::env::var("RUNS")
        .ok()
        .and_then(|r| r.parse().ok())
        .unwrap_or(1);
    // the fastest run, with its report; and the least assembly time of all runs
    let mut best: Option<(f64, eells::Spline)> = None;
    let mut least_assembly = f64::INFINITY;
    for _ in 0..runs {
        let t = Instant::now();
        let fit = p.fit().unwrap();
        let dt = t.elapsed().as_secs_f64();
        least_assembly = least_assembly.min(fit.report().timings.assembly);
        if best.as_ref().is_none_or(|(b, _)| dt < *b) {
            best = Some((dt, fit));
        }
    }
    let (dt, s) = best.expect("at least one run");
    if runs > 1 {
        println!("least assembly time of {runs} runs: {least_assembly:.4} s");
    }
    let r = s.report();
    println!(
        "{dt:.4} s, {} steps (+{} coarse, +{} free), stop {:?}, objective {:.12e}, |g| {:.3e}",
        r.iterations, r.coarse_iterations, r.free_iterations, r.stop, r.objective, r.gradient_norm
    );
    for h in &r.history {
        println!(
            "  t {:.3} change {:.3e} objective {:.12e} newton {}",
            h.step_length, h.max_change, h.objective, h.newton
        );
    }
    println!("{:#?}", r.timings);
}
