use eells::{manifold::Euclidean, Grid, Problem, SolverOptions};
fn main() {
    let text = std::fs::read_to_string("crates/eells/tests/fixtures/smoothing_spline_1d.json").unwrap();
    let v: serde_json::Value = serde_json::from_str(&text).unwrap();
    let case = &v["cases"][2];
    for points in [3201usize] {
      for ridge in [1e-12, 1e-14] {
        let grid = Grid::interval(case["lo"].as_f64().unwrap(), case["hi"].as_f64().unwrap(), points).unwrap();
        let mut pr = Problem::new(grid, Euclidean::new(1)).weight(case["weight"].as_f64().unwrap()).options(SolverOptions{ridge, tolerance: 1e-10, max_iterations: 100, ..Default::default()});
        for (x, y) in case["x"].as_array().unwrap().iter().zip(case["y"].as_array().unwrap()) {
            pr = pr.sample([x.as_f64().unwrap()], [y[0].as_f64().unwrap()]);
        }
        let s = pr.fit().unwrap();
        let mut line = String::new();
        for (k, (x, y)) in case["eval_x"].as_array().unwrap().iter().zip(case["eval_y"].as_array().unwrap()).enumerate() {
            if k % 20 != 0 { continue; }
            let e = s.eval(&[x.as_f64().unwrap()]).unwrap()[0] - y[0].as_f64().unwrap();
            line += &format!(" {:.2}:{:+.1e}", x.as_f64().unwrap(), e);
        }
        println!("{points} {ridge} it {} {:?}:{line} {:?}", s.report().iterations, s.report().stop, s.report().history.iter().map(|h| h.max_change).collect::<Vec<_>>());
    }}
}
