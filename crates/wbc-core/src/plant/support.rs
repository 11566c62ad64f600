//! The reduced plant's support polygon (convex hull of the soles of the feet
//! on the ground) and the ZMP's margins to it along x and y.

/// A convex polygon of at most 8 vertices, counter-clockwise.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Polygon {
    vertices: [[f64; 2]; 8],
    len: usize,
}

fn cross(o: &[f64; 2], a: &[f64; 2], b: &[f64; 2]) -> f64 {
    (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
}

impl Polygon {
    /// The convex hull of `points` (monotone chain).
    pub fn hull(points: &[[f64; 2]; 8]) -> Self {
        let mut p = *points;
        p.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        let mut hull = [[0.0; 2]; 16];
        let mut k = 0;
        for q in &p {
            while k >= 2 && cross(&hull[k - 2], &hull[k - 1], q) <= 0.0 {
                k -= 1;
            }
            hull[k] = *q;
            k += 1;
        }
        let lower = k + 1;
        for q in p.iter().rev().skip(1) {
            while k >= lower && cross(&hull[k - 2], &hull[k - 1], q) <= 0.0 {
                k -= 1;
            }
            hull[k] = *q;
            k += 1;
        }
        let len = k.saturating_sub(1).min(8);
        let mut vertices = [[0.0; 2]; 8];
        vertices[..len].copy_from_slice(&hull[..len]);
        Self { vertices, len }
    }

    /// The vertices, counter-clockwise.
    pub fn vertices(&self) -> &[[f64; 2]] {
        &self.vertices[..self.len]
    }

    /// Whether `p` is inside or on the boundary.
    pub fn contains(&self, p: &[f64; 2]) -> bool {
        let v = self.vertices();
        if v.len() < 3 {
            return false;
        }
        (0..v.len()).all(|i| cross(&v[i], &v[(i + 1) % v.len()], p) >= -1e-15)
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
