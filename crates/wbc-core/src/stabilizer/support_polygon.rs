//! The support polygon: the convex hull of the sensor rectangles of the feet
//! in contact, in the right-sole frame, so the desired ZMP can be kept where
//! the feet can put it (section 2.2.3, Fig. 8).

use nalgebra::Vector2;

/// Most vertices a hull of two feet can have (two rectangles).
pub const MAX_VERTICES: usize = 8;

/// A convex polygon of at most [`MAX_VERTICES`] vertices, counter-clockwise,
/// held by value: building and querying it never allocates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SupportPolygon {
    /// The vertices, then the first one again (when there is one): each
    /// edge is a window of two, with neither a division nor a chained iterator.
    vertices: [Vector2<f64>; MAX_VERTICES + 1],
    n: usize,
}

impl Default for SupportPolygon {
    fn default() -> Self {
        Self {
            vertices: [Vector2::zeros(); MAX_VERTICES + 1],
            n: 0,
        }
    }
}

fn cross(o: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> f64 {
    (a.x - o.x) * (b.y - o.y) - (a.y - o.y) * (b.x - o.x)
}

/// `a` before `b` in (x, y) order, for finite points.
fn lexicographic_lt(a: &Vector2<f64>, b: &Vector2<f64>) -> bool {
    a.x < b.x || (a.x == b.x && a.y < b.y)
}

/// Nearest point to `p` on the segment `a`-`b`.
fn nearest_on_segment(p: &Vector2<f64>, a: &Vector2<f64>, b: &Vector2<f64>) -> Vector2<f64> {
    let d = b - a;
    let len2 = d.norm_squared();
    if len2 <= 0.0 {
        return *a;
    }
    let s = ((p - a).dot(&d) / len2).clamp(0.0, 1.0);
    a + d * s
}

/// Monotone chain: the chain `hull[..k]` extended by each of `points`,
/// its last points that would not turn left on the way to it dropped first,
/// down to at least `floor - 1` of them; the new length.
fn chain<'a>(
    hull: &mut [Vector2<f64>; 2 * MAX_VERTICES],
    mut k: usize,
    floor: usize,
    points: impl Iterator<Item = &'a Vector2<f64>>,
) -> usize {
    let floor = floor.max(2);
    for p in points {
        // Never false: at most 2 m - 1 < 2 * MAX_VERTICES points are pushed.
        while k >= floor && k < hull.len() && cross(&hull[k - 2], &hull[k - 1], p) <= 0.0 {
            k -= 1;
        }
        if let Some(slot) = hull.get_mut(k) {
            *slot = *p;
            k += 1;
        }
    }
    k
}

impl SupportPolygon {
    /// Convex hull of `points` (Andrew's monotone chain); points past the
    /// first [`MAX_VERTICES`] and non-finite ones are ignored.
    pub fn from_points(points: &[Vector2<f64>]) -> Self {
        let mut buffer = [Vector2::zeros(); MAX_VERTICES];
        let mut m = 0;
        for p in points {
            if m == MAX_VERTICES {
                break;
            }
            if p.x.is_finite() && p.y.is_finite() {
                buffer[m] = *p;
                m += 1;
            }
        }
        let pts = &mut buffer[..m];
        // Insertion sort by (x, y): at most 8 points, each moved down past
        // the ones after it.
        for i in 1..pts.len() {
            let key = pts[i];
            let mut j = i;
            while j > 0 && lexicographic_lt(&key, &pts[j - 1]) {
                pts[j] = pts[j - 1];
                j -= 1;
            }
            pts[j] = key;
        }
        let mut hull = [Vector2::zeros(); 2 * MAX_VERTICES];
        let k = chain(&mut hull, 0, 2, pts.iter());
        let k = chain(&mut hull, k, k + 1, pts[..m.saturating_sub(1)].iter().rev());
        // The chain ends on its first point; one or two points stay as they are.
        let n = if m <= 1 { m } else { (k - 1).min(MAX_VERTICES) };
        let mut vertices = [Vector2::zeros(); MAX_VERTICES + 1];
        vertices[..n].copy_from_slice(&hull[..n]);
        vertices[n] = hull[0];
        Self { vertices, n }
    }

    /// The vertices, counter-clockwise (empty when no foot is in contact).
    pub fn vertices(&self) -> &[Vector2<f64>] {
        &self.vertices[..self.n]
    }

    /// Each edge as (start, end), the last closing on the first vertex.
    fn edges(&self) -> impl Iterator<Item = (&Vector2<f64>, &Vector2<f64>)> {
        let closed = if self.n == 0 {
            &self.vertices[..0]
        } else {
            &self.vertices[..=self.n]
        };
        closed.windows(2).map(|w| (&w[0], &w[1]))
    }

    /// Whether `p` is inside or on the boundary.
    pub fn contains(&self, p: &Vector2<f64>) -> bool {
        match self.n {
            0 => false,
            1 | 2 => (self.project(p) - p).norm() <= 1e-12,
            _ => self.edges().all(|(a, b)| cross(a, b, p) >= 0.0),
        }
    }

    /// `p` itself when inside, else the nearest point of the boundary; `p`
    /// when the polygon is empty (no support, nothing to keep it in).
    pub fn project(&self, p: &Vector2<f64>) -> Vector2<f64> {
        let n = self.n;
        if n == 0 {
            return *p;
        }
        if n >= 3 && self.contains(p) {
            return *p;
        }
        let mut best = self.vertices[0];
        let mut best_d = (best - p).norm_squared();
        for (a, b) in self.edges() {
            let q = nearest_on_segment(p, a, b);
            let d = (q - p).norm_squared();
            if d < best_d {
                best = q;
                best_d = d;
            }
        }
        best
    }

    /// Signed distance from `p` to the boundary, positive inside (m); `None`
    /// without support. The margin the ZMP keeps from tipping a foot.
    pub fn margin(&self, p: &Vector2<f64>) -> Option<f64> {
        if self.n == 0 {
            return None;
        }
        // The nearest edge by squared distance, one root at the end: the root
        // is monotonic and correctly rounded, so the same figure as the
        // smallest of the roots.
        let mut d2 = f64::INFINITY;
        for (a, b) in self.edges() {
            let q = nearest_on_segment(p, a, b);
            d2 = d2.min((q - p).norm_squared());
        }
        let d = d2.sqrt();
        Some(if self.n >= 3 && self.contains(p) {
            d
        } else {
            -d
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn v(x: f64, y: f64) -> Vector2<f64> {
        Vector2::new(x, y)
    }

    fn rect(cx: f64, cy: f64, hx: f64, hy: f64) -> [Vector2<f64>; 4] {
        [
            v(cx - hx, cy - hy),
            v(cx + hx, cy - hy),
            v(cx + hx, cy + hy),
            v(cx - hx, cy + hy),
        ]
    }

    #[test]
    fn hull_of_two_feet_side_by_side_is_their_bounding_rectangle() {
        let mut pts = [Vector2::zeros(); 8];
        pts[..4].copy_from_slice(&rect(0.0, 0.0, 0.04, 0.02));
        pts[4..].copy_from_slice(&rect(0.0, 0.09, 0.04, 0.02));
        let h = SupportPolygon::from_points(&pts);
        assert_eq!(h.vertices().len(), 4);
        for c in rect(0.0, 0.045, 0.04, 0.065) {
            assert!(h.vertices().iter().any(|p| (p - c).norm() < 1e-15), "{c}");
        }
        // The midpoint between the feet is inside; a point beyond a toe is not.
        assert!(h.contains(&v(0.0, 0.045)));
        assert!(!h.contains(&v(0.05, 0.045)));
        assert!((h.project(&v(0.05, 0.045)) - v(0.04, 0.045)).norm() < 1e-15);
        assert!((h.margin(&v(0.0, 0.045)).expect("support") - 0.04).abs() < 1e-15);
        assert!((h.margin(&v(0.05, 0.045)).expect("support") + 0.01).abs() < 1e-15);
    }

    #[test]
    fn staggered_feet_give_a_hexagon_with_the_diagonal_edges() {
        let mut pts = [Vector2::zeros(); 8];
        pts[..4].copy_from_slice(&rect(0.0, 0.0, 0.04, 0.02));
        pts[4..].copy_from_slice(&rect(0.03, 0.09, 0.04, 0.02));
        let h = SupportPolygon::from_points(&pts);
        assert_eq!(h.vertices().len(), 6);
        // Counter-clockwise: every turn is to the left.
        let n = h.vertices().len();
        for i in 0..n {
            let (a, b, c) = (
                h.vertices()[i],
                h.vertices()[(i + 1) % n],
                h.vertices()[(i + 2) % n],
            );
            assert!(cross(&a, &b, &c) > 0.0);
        }
        // Just outside the diagonal from the right toe to the left toe.
        assert!(!h.contains(&v(0.069, 0.045)));
        assert!(h.contains(&v(0.05, 0.045)));
    }

    /// Andrew's monotone chain as plainly written: the hull above must
    /// give the same vertices, bit for bit, in the same order.
    fn plain_hull(points: &[Vector2<f64>]) -> Vec<Vector2<f64>> {
        let mut pts: Vec<_> = points
            .iter()
            .filter(|p| p.x.is_finite() && p.y.is_finite())
            .take(MAX_VERTICES)
            .copied()
            .collect();
        // A stable sort, as the insertion sort.
        pts.sort_by(|a, b| {
            if lexicographic_lt(a, b) {
                std::cmp::Ordering::Less
            } else if lexicographic_lt(b, a) {
                std::cmp::Ordering::Greater
            } else {
                std::cmp::Ordering::Equal
            }
        });
        let m = pts.len();
        let mut hull: Vec<Vector2<f64>> = Vec::new();
        for p in &pts {
            while hull.len() >= 2 && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0 {
                hull.pop();
            }
            hull.push(*p);
        }
        let lower = hull.len() + 1;
        for p in pts[..m.saturating_sub(1)].iter().rev() {
            while hull.len() >= lower
                && cross(&hull[hull.len() - 2], &hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(*p);
        }
        let n = if m <= 1 {
            m
        } else {
            (hull.len() - 1).min(MAX_VERTICES)
        };
        hull.truncate(n);
        hull
    }

    #[test]
    fn the_hull_is_the_plain_monotone_chains() {
        let mut seed = 7u64;
        let mut next = || crate::testing::unit_draw(&mut seed);
        for trial in 0..20000 {
            let count = trial % 11;
            let pts: Vec<Vector2<f64>> = (0..count)
                .map(|i| {
                    // Coarse grids give ties and collinear points; a few NaNs and zeros of both signs.
                    let (x, y) = match trial % 5 {
                        0 => ((next() * 4.0).floor(), (next() * 4.0).floor()),
                        1 => (next() - 0.5, next() - 0.5),
                        2 => (0.1 * (i % 3) as f64, -0.0),
                        3 if i == 2 => (f64::NAN, next()),
                        _ => ((next() * 3.0).floor() * 0.1, next()),
                    };
                    v(x, y)
                })
                .collect();
            let got = SupportPolygon::from_points(&pts);
            let want = plain_hull(&pts);
            let bits = |p: &[Vector2<f64>]| -> Vec<(u64, u64)> {
                p.iter().map(|q| (q.x.to_bits(), q.y.to_bits())).collect()
            };
            assert_eq!(bits(got.vertices()), bits(&want), "{pts:?}");
        }
    }

    #[test]
    fn one_foot_and_degenerate_inputs() {
        let h = SupportPolygon::from_points(&rect(0.01, 0.0, 0.04, 0.02));
        assert_eq!(h.vertices().len(), 4);
        assert!((h.project(&v(0.0, 0.5)) - v(0.0, 0.02)).norm() < 1e-15);
        let empty = SupportPolygon::from_points(&[]);
        assert_eq!(empty.project(&v(1.0, 2.0)), v(1.0, 2.0));
        assert_eq!(empty.margin(&v(1.0, 2.0)), None);
        let point = SupportPolygon::from_points(&[v(1.0, 1.0), v(1.0, 1.0)]);
        assert!((point.project(&v(0.0, 1.0)) - v(1.0, 1.0)).norm() < 1e-15);
        let nan = SupportPolygon::from_points(&[v(f64::NAN, 0.0), v(0.0, 0.0), v(1.0, 0.0)]);
        assert_eq!(nan.vertices().len(), 2);
        assert!((nan.project(&v(0.5, 1.0)) - v(0.5, 0.0)).norm() < 1e-15);
    }
}
