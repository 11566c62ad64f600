//! The reduced plant's support polygon (convex hull of the soles of the feet
//! on the ground, built as the stabilizer builds its own) and the ZMP's
//! margins to it along x and y.

use nalgebra::Vector2;

use crate::stabilizer::support_polygon::SupportPolygon;

/// The support polygon the controller keeps its desired ZMP in
/// ([`SupportPolygon`]), with the margins along x and y the plant reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polygon(SupportPolygon);

fn vector(p: &[f64; 2]) -> Vector2<f64> {
    Vector2::new(p[0], p[1])
}

impl Polygon {
    /// The convex hull of `points`.
    pub fn hull(points: &[[f64; 2]; 8]) -> Self {
        Self(SupportPolygon::from_points(&points.map(|p| vector(&p))))
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[Vector2<f64>] {
        self.0.vertices()
    }

    /// Whether `p` is inside or on the boundary.
    pub fn contains(&self, p: &[f64; 2]) -> bool {
        self.0.contains(&vector(p))
    }

    /// The polygon's extent along axis `a` (0 = x, 1 = y) on the line
    /// through `p` parallel to that axis, if the line meets the polygon.
    fn extent(&self, p: &[f64; 2], a: usize) -> Option<(f64, f64)> {
        let o = 1 - a;
        let v = self.vertices();
        let mut range: Option<(f64, f64)> = None;
        for i in 0..v.len() {
            let (s, e) = (v[i], v[(i + 1) % v.len()]);
            let (lo, hi) = if s[o] <= e[o] {
                (s[o], e[o])
            } else {
                (e[o], s[o])
            };
            if p[o] < lo || p[o] > hi {
                continue;
            }
            let mut add = |x: f64| {
                range = Some(range.map_or((x, x), |(a, b)| (a.min(x), b.max(x))));
            };
            if hi - lo <= 0.0 {
                add(s[a]);
                add(e[a]);
            } else {
                add(s[a] + (p[o] - s[o]) * (e[a] - s[a]) / (e[o] - s[o]));
            }
        }
        range
    }

    /// Margins of `p` along x and y: the distance to the nearer edge of the
    /// polygon along each axis; negative outside (then minus the distance to
    /// the polygon along that axis, or to its bounding box when the line
    /// misses it).
    pub fn margins(&self, p: &[f64; 2]) -> [f64; 2] {
        let mut m = [0.0; 2];
        for (a, m) in m.iter_mut().enumerate() {
            *m = match self.extent(p, a) {
                Some((lo, hi)) => (p[a] - lo).min(hi - p[a]),
                None => {
                    let o = 1 - a;
                    let v = self.vertices();
                    let lo = v.iter().map(|q| q[o]).fold(f64::INFINITY, f64::min);
                    let hi = v.iter().map(|q| q[o]).fold(f64::NEG_INFINITY, f64::max);
                    -(lo - p[o]).max(p[o] - hi).max(0.0)
                }
            };
        }
        m
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn two_feet() -> Polygon {
        Polygon::hull(&[
            [0.04, -0.02],
            [0.04, 0.02],
            [-0.04, -0.02],
            [-0.04, 0.02],
            [0.04, 0.07],
            [0.04, 0.11],
            [-0.04, 0.07],
            [-0.04, 0.11],
        ])
    }

    #[test]
    fn hull_of_two_rectangles_is_their_bounding_rectangle() {
        let h = two_feet();
        assert_eq!(h.vertices().len(), 4);
        assert!(h.contains(&[0.0, 0.045]));
        assert!(!h.contains(&[0.05, 0.0]));
    }

    #[test]
    fn margins_inside_and_outside() {
        let h = two_feet();
        let m = h.margins(&[0.01, 0.045]);
        assert!(
            (m[0] - 0.03).abs() < 1e-12 && (m[1] - 0.065).abs() < 1e-12,
            "{m:?}"
        );
        let m = h.margins(&[0.05, 0.0]);
        assert!((m[0] + 0.01).abs() < 1e-12, "{m:?}");
        // Beyond the side: the x line misses the polygon.
        let m = h.margins(&[0.0, 0.13]);
        assert!(
            (m[1] + 0.02).abs() < 1e-12 && (m[0] + 0.02).abs() < 1e-12,
            "{m:?}"
        );
    }
}
