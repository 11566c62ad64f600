//! Stability margins of section 2.2.3: how far the ZMP stayed from the edges
//! of the stance sole over one stance interval `[ts_i, ts_f]`.
//!
//! The paper writes the sole length and width as alpha and beta; they are not
//! the alpha of eq. (13)-(14) nor the beta of eq. (9). Here they are
//! `sole_length` and `sole_width`.

use nalgebra::Vector2;

use crate::stabilizer::FootZmp;

fn min_opt(a: Option<f64>, b: f64) -> Option<f64> {
    Some(match a {
        Some(a) if a <= b => a,
        _ => b,
    })
}

/// Margins of one foot over its current stance interval.
///
/// `Mx1 = L/2 + min dZMP_x`, `Mx2 = L/2 - max dZMP_x`, `Mx = min(Mx1, Mx2)`,
/// and likewise `My` with the width `W` (section 2.2.3). Equivalently
/// `Mx = L/2 - max |dZMP_x|`: the distance from the farthest excursion of the
/// ZMP to the nearest edge. Negative means the ZMP left the sole rectangle.
#[derive(Clone, Debug)]
pub struct StabilityMargins {
    length: f64,
    width: f64,
    min_d: Vector2<f64>,
    max_d: Vector2<f64>,
    samples: u64,
    /// `Mx` and `My` as of the last sample (meaningful once there is one).
    mx: f64,
    my: f64,
    mx_min: Option<f64>,
    my_min: Option<f64>,
}

impl StabilityMargins {
    /// Margins for a sole rectangle `sole_length` (x) by `sole_width` (y), in m;
    /// negative or non-finite sizes count as zero.
    pub fn new(sole_length: f64, sole_width: f64) -> Self {
        let size = |s: f64| if s.is_finite() && s > 0.0 { s } else { 0.0 };
        Self {
            length: size(sole_length),
            width: size(sole_width),
            min_d: Vector2::zeros(),
            max_d: Vector2::zeros(),
            samples: 0,
            mx: 0.0,
            my: 0.0,
            mx_min: None,
            my_min: None,
        }
    }

    /// Sole length (m).
    pub fn sole_length(&self) -> f64 {
        self.length
    }

    /// Sole width (m).
    pub fn sole_width(&self) -> f64 {
        self.width
    }

    /// Starts a new stance interval (`ts_i`); the run minima are kept.
    pub fn reset(&mut self) {
        self.min_d = Vector2::zeros();
        self.max_d = Vector2::zeros();
        self.samples = 0;
    }

    /// Forgets everything, run minima included.
    pub fn reset_run(&mut self) {
        self.reset();
        self.mx_min = None;
        self.my_min = None;
    }

    /// Adds one sample `dZMP(t)`: the ZMP minus the centre of the stance sole,
    /// in the sole frame (m). Non-finite samples are ignored.
    pub fn update(&mut self, dzmp: Vector2<f64>) {
        if !(dzmp.x.is_finite() && dzmp.y.is_finite()) {
            return;
        }
        if self.samples == 0 {
            self.min_d = dzmp;
            self.max_d = dzmp;
        } else {
            self.min_d = self.min_d.inf(&dzmp);
            self.max_d = self.max_d.sup(&dzmp);
        }
        self.samples += 1;
        (self.mx, self.my) = (self.margin_x(), self.margin_y());
        self.mx_min = min_opt(self.mx_min, self.mx);
        self.my_min = min_opt(self.my_min, self.my);
    }

    fn margin_x(&self) -> f64 {
        let mx1 = self.length / 2.0 + self.min_d.x;
        let mx2 = self.length / 2.0 - self.max_d.x;
        mx1.min(mx2)
    }

    fn margin_y(&self) -> f64 {
        let my1 = self.width / 2.0 + self.min_d.y;
        let my2 = self.width / 2.0 - self.max_d.y;
        my1.min(my2)
    }

    /// `Mx` over the current interval; `None` before its first sample.
    pub fn mx(&self) -> Option<f64> {
        (self.samples > 0).then_some(self.mx)
    }

    /// `My` over the current interval; `None` before its first sample.
    pub fn my(&self) -> Option<f64> {
        (self.samples > 0).then_some(self.my)
    }

    /// Smallest `Mx` over every interval since the last [`Self::reset_run`].
    pub fn mx_min(&self) -> Option<f64> {
        self.mx_min
    }

    /// Smallest `My` over every interval since the last [`Self::reset_run`].
    pub fn my_min(&self) -> Option<f64> {
        self.my_min
    }

    /// Number of samples in the current interval.
    pub fn samples(&self) -> u64 {
        self.samples
    }
}

/// Margins of both feet, with the stance intervals found from the forces.
///
/// A foot is in stance while it is in contact and its normal force is above
/// `force_threshold`; a new interval starts at each landing (`ts_i`) and ends
/// at lift-off (`ts_f`). The current margins are those of the support
/// foot, or the smaller of the two in double support.
#[derive(Clone, Debug)]
pub struct MarginTracker {
    left: StabilityMargins,
    right: StabilityMargins,
    force_threshold: f64,
    left_stance: bool,
    right_stance: bool,
    mx_min: Option<f64>,
    my_min: Option<f64>,
}

impl MarginTracker {
    /// Both soles `sole_length` by `sole_width` (m); stance above
    /// `force_threshold` (N).
    pub fn new(sole_length: f64, sole_width: f64, force_threshold: f64) -> Self {
        Self {
            left: StabilityMargins::new(sole_length, sole_width),
            right: StabilityMargins::new(sole_length, sole_width),
            force_threshold,
            left_stance: false,
            right_stance: false,
            mx_min: None,
            my_min: None,
        }
    }

    fn is_stance(&self, foot: &FootZmp) -> bool {
        foot.in_contact
            && foot.normal_force > self.force_threshold
            && foot.zmp.x.is_finite()
            && foot.zmp.y.is_finite()
    }

    /// One sample per foot: its ZMP relative to its sole centre, its normal
    /// force and its contact flag (as given by [`crate::stabilizer::foot_zmp`]).
    pub fn update(&mut self, left: &FootZmp, right: &FootZmp) {
        let l = self.is_stance(left);
        let r = self.is_stance(right);
        if l && !self.left_stance {
            self.left.reset();
        }
        if r && !self.right_stance {
            self.right.reset();
        }
        self.left_stance = l;
        self.right_stance = r;
        if l {
            self.left.update(left.zmp);
        }
        if r {
            self.right.update(right.zmp);
        }
        if let Some(mx) = self.mx() {
            self.mx_min = min_opt(self.mx_min, mx);
        }
        if let Some(my) = self.my() {
            self.my_min = min_opt(self.my_min, my);
        }
    }

    fn current(&self, f: impl Fn(&StabilityMargins) -> Option<f64>) -> Option<f64> {
        let l = if self.left_stance {
            f(&self.left)
        } else {
            None
        };
        let r = if self.right_stance {
            f(&self.right)
        } else {
            None
        };
        match (l, r) {
            (Some(a), Some(b)) => Some(a.min(b)),
            (a, None) => a,
            (None, b) => b,
        }
    }

    /// Current `Mx` of the support foot (feet); `None` with no foot in stance.
    pub fn mx(&self) -> Option<f64> {
        self.current(StabilityMargins::mx)
    }

    /// Current `My` of the support foot (feet); `None` with no foot in stance.
    pub fn my(&self) -> Option<f64> {
        self.current(StabilityMargins::my)
    }

    /// Smallest current `Mx` seen since construction or [`Self::reset`].
    pub fn mx_min(&self) -> Option<f64> {
        self.mx_min
    }

    /// Smallest current `My` seen since construction or [`Self::reset`].
    pub fn my_min(&self) -> Option<f64> {
        self.my_min
    }

    /// Whether the left foot is in stance.
    pub fn left_stance(&self) -> bool {
        self.left_stance
    }

    /// Whether the right foot is in stance.
    pub fn right_stance(&self) -> bool {
        self.right_stance
    }

    /// Left foot margins.
    pub fn left(&self) -> &StabilityMargins {
        &self.left
    }

    /// Right foot margins.
    pub fn right(&self) -> &StabilityMargins {
        &self.right
    }

    /// Forgets everything.
    pub fn reset(&mut self) {
        self.left.reset_run();
        self.right.reset_run();
        self.left_stance = false;
        self.right_stance = false;
        self.mx_min = None;
        self.my_min = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const L: f64 = 0.108;
    const W: f64 = 0.073;

    fn close(a: Option<f64>, b: f64) -> bool {
        a.is_some_and(|a| (a - b).abs() < 1e-15)
    }

    fn foot(x: f64, y: f64, force: f64) -> FootZmp {
        FootZmp {
            zmp: Vector2::new(x, y),
            normal_force: force,
            in_contact: force >= 10.0,
        }
    }

    #[test]
    fn known_sequence() {
        let mut m = StabilityMargins::new(L, W);
        assert_eq!(m.mx(), None);
        for (x, y) in [(0.01, 0.0), (-0.02, 0.005), (0.03, -0.01)] {
            m.update(Vector2::new(x, y));
        }
        // Mx1 = 0.054 - 0.02 = 0.034, Mx2 = 0.054 - 0.03 = 0.024.
        assert!(close(m.mx(), 0.024));
        // My1 = 0.0365 - 0.01 = 0.0265, My2 = 0.0365 - 0.005 = 0.0315.
        assert!(close(m.my(), 0.0265));
        assert_eq!(m.samples(), 3);
    }

    #[test]
    fn single_sample_and_outside_the_sole() {
        let mut m = StabilityMargins::new(L, W);
        m.update(Vector2::new(0.0, 0.0));
        assert!(close(m.mx(), L / 2.0));
        assert!(close(m.my(), W / 2.0));
        m.update(Vector2::new(-0.06, 0.04));
        assert!(close(m.mx(), -0.006));
        assert!(close(m.my(), W / 2.0 - 0.04));
        m.update(Vector2::new(f64::NAN, 0.0));
        assert_eq!(m.samples(), 2);
    }

    #[test]
    fn run_minimum_survives_a_new_interval() {
        let mut m = StabilityMargins::new(L, W);
        m.update(Vector2::new(0.04, 0.0));
        assert!(close(m.mx(), 0.014));
        m.reset();
        assert_eq!(m.mx(), None);
        m.update(Vector2::new(0.01, 0.0));
        assert!(close(m.mx(), 0.044));
        assert!(close(m.mx_min(), 0.014));
        assert!(close(m.my_min(), W / 2.0));
        m.reset_run();
        assert_eq!(m.mx_min(), None);
    }

    #[test]
    fn tracker_follows_stance_intervals() {
        let mut t = MarginTracker::new(L, W, 10.0);
        assert_eq!(t.mx(), None);
        // Double support: left ZMP 0.02 ahead, right 0.01 behind.
        t.update(&foot(0.02, 0.0, 40.0), &foot(-0.01, 0.0, 40.0));
        assert!(t.left_stance() && t.right_stance());
        assert!(close(t.mx(), 0.034));
        // Left lifts off: only the right foot counts.
        t.update(&foot(0.0, 0.0, 0.0), &foot(-0.01, 0.01, 80.0));
        assert!(!t.left_stance());
        assert!(close(t.mx(), 0.044));
        assert!(close(t.my(), W / 2.0 - 0.01));
        // Left lands again: a fresh interval for it, the right one continues.
        t.update(&foot(0.0, 0.0, 40.0), &foot(0.0, 0.0, 40.0));
        assert!(close(t.left().mx(), L / 2.0));
        assert_eq!(t.left().samples(), 1);
        assert_eq!(t.right().samples(), 3);
        assert!(close(t.mx(), 0.044));
        assert!(close(t.mx_min(), 0.034));
        assert!(close(t.my_min(), W / 2.0 - 0.01));
    }

    #[test]
    fn threshold_decides_stance() {
        let mut t = MarginTracker::new(L, W, 20.0);
        // In contact but below the stance threshold.
        t.update(&foot(0.05, 0.0, 15.0), &foot(0.0, 0.0, 60.0));
        assert!(!t.left_stance());
        assert!(close(t.mx(), L / 2.0));
        t.reset();
        assert_eq!(t.mx_min(), None);
        assert!(!t.right_stance());
    }
}
