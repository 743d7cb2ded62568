//! [`MetricSpec`]: the conformal metric Ω·δ of Appendix D by its values at the grid nodes, or as
//! the edge metric of an image with one pixel per node.

use super::field;
use crate::error::{Error, Field, Result};
use crate::{Grid, Metric, Problem};

/// A metric on the domain as the command line's problem files and the Python package give it;
/// [`MetricSpec::build`] checks it against the grid and makes the [`Metric`].
#[derive(Debug, Clone, PartialEq)]
pub enum MetricSpec {
    /// Ω at every grid node, in the grid's node order (first axis fastest): [`Metric::from_values`].
    Values(Vec<f64>),
    /// The edge metric Ω = 1 + edge_gain · (g_σ ∗ Σ_c |∇I_c|²) of an image
    /// ([`Metric::from_gradients`]) on a rectangle of `width` × `height` nodes, pixel (column i,
    /// row j) at node (i, j).
    Edges {
        /// Image width in pixels: the domain's node count on axis 0.
        width: usize,
        /// Image height in pixels: the domain's node count on axis 1.
        height: usize,
        /// The channels, each row-major with values in [0, 1] (one: a grey image).
        channels: Vec<Vec<f64>>,
        /// The gain G (default [`Metric::DEFAULT_EDGE_GAIN`]).
        edge_gain: f64,
        /// The Gaussian σ in pixels (default [`Metric::DEFAULT_EDGE_BLUR`]).
        edge_blur: f64,
    },
}

impl MetricSpec {
    /// `problem` with this metric on its grid ([`MetricSpec::build`]). A problem whose grid
    /// is chosen from the data ([`Problem::grid_from_data`]) cannot take one (the error
    /// [`Problem::fit`] gives, about `metric`): the metric is given per node.
    pub fn apply(&self, problem: Problem) -> Result<Problem> {
        if problem.chooses_grid_from_data() {
            return Err(crate::problem::metric_needs_points());
        }
        let metric = self.build(problem.grid())?;
        Ok(problem.metric(metric))
    }

    /// The metric on `grid`, checked: one finite positive value per node
    /// (`metric.values[7]: must be positive, got 0`), or an image of exactly the grid's nodes
    /// on a rectangle (`metric.edge_image: …`) with a valid gain and blur (`metric.edge_gain: …`).
    pub fn build(&self, grid: &Grid) -> Result<Metric> {
        match self {
            MetricSpec::Values(values) => {
                if values.len() != grid.len() {
                    return Err(invalid(
                        field::VALUES,
                        format!(
                            "expected one value per grid node ({}), got {}",
                            grid.len(),
                            values.len()
                        ),
                    ));
                }
                Metric::from_values(values.clone()).map_err(named)
            }
            MetricSpec::Edges {
                width,
                height,
                channels,
                edge_gain,
                edge_blur,
            } => {
                check_image_grid(*width, *height, grid)?;
                let channels: Vec<&[f64]> = channels.iter().map(Vec::as_slice).collect();
                Metric::from_gradients(*width, *height, &channels, *edge_gain, *edge_blur)
                    .map_err(named)
            }
        }
    }
}

/// An image of `width` × `height` pixels needs a rectangle domain of exactly that many nodes.
fn check_image_grid(width: usize, height: usize, grid: &Grid) -> Result<()> {
    let shape = grid.shape();
    let periodic = grid.axes().iter().any(|a| a.periodic);
    if shape.len() != 2 || periodic {
        return Err(invalid(
            field::EDGE_IMAGE,
            format!(
                "an image metric needs a rectangle domain (one node per pixel), got a domain \
                 with {} {}",
                shape.len(),
                if shape.len() == 1 { "axis" } else { "axes" }
            ),
        ));
    }
    if shape != [width, height] {
        return Err(invalid(
            field::EDGE_IMAGE,
            format!(
                "the image is {width}×{height} pixels, so the domain needs points [{width}, \
                 {height}] (one node per pixel), got [{}, {}]",
                shape[0], shape[1]
            ),
        ));
    }
    Ok(())
}

/// An error about `metric.key`.
fn invalid(key: &str, message: impl Into<String>) -> Error {
    Error::invalid(Field::Input(format!("{}.{key}", field::METRIC)), message)
}

/// The metric's own fields under the names of a problem file's `"metric"` object.
fn named(e: Error) -> Error {
    e.map_field(|f| {
        let name = |key: &str, k: Option<usize>| {
            let index = k.map(|k| format!("[{k}]")).unwrap_or_default();
            Field::Input(format!("{}.{key}{index}", field::METRIC))
        };
        match f {
            Field::Metric(k) => name(field::VALUES, k),
            Field::EdgeGain => name(field::EDGE_GAIN, None),
            Field::EdgeBlur => name(field::EDGE_BLUR, None),
            Field::Image | Field::Channel(_) => name(field::EDGE_IMAGE, None),
            other => other,
        }
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(points: [usize; 2]) -> Grid {
        Grid::rectangle([0.0, 0.0], [1.0, 1.0], points).unwrap()
    }

    fn err(spec: MetricSpec, grid: &Grid) -> String {
        spec.build(grid).unwrap_err().to_string()
    }

    fn edges(width: usize, height: usize, edge_gain: f64) -> MetricSpec {
        MetricSpec::Edges {
            width,
            height,
            channels: vec![vec![0.5; width * height]],
            edge_gain,
            edge_blur: 1.0,
        }
    }

    #[test]
    fn values_are_checked_against_the_grid() {
        let g = grid([2, 3]);
        let m = MetricSpec::Values(vec![2.0; 6]).build(&g).unwrap();
        assert_eq!(m.values(), [2.0; 6]);
        assert_eq!(
            err(MetricSpec::Values(vec![1.0; 5]), &g),
            "metric.values: expected one value per grid node (6), got 5"
        );
        let mut v = vec![1.0; 6];
        v[4] = 0.0;
        assert_eq!(
            err(MetricSpec::Values(v), &g),
            "metric.values[4]: must be positive, got 0"
        );
    }

    #[test]
    fn an_image_needs_one_node_per_pixel() {
        assert!(edges(4, 3, 1.0).build(&grid([4, 3])).is_ok());
        assert_eq!(
            err(edges(4, 3, 1.0), &grid([3, 4])),
            "metric.edge_image: the image is 4×3 pixels, so the domain needs points [4, 3] \
             (one node per pixel), got [3, 4]"
        );
        let line = Grid::interval(0.0, 1.0, 12).unwrap();
        assert_eq!(
            err(edges(4, 3, 1.0), &line),
            "metric.edge_image: an image metric needs a rectangle domain (one node per pixel), \
             got a domain with 1 axis"
        );
        assert_eq!(
            err(edges(4, 3, -1.0), &grid([4, 3])),
            "metric.edge_gain: must be a non-negative finite number, got -1"
        );
    }
}
