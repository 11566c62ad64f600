//! ZMP of each foot from its four force sensors, and the weighted ZMP error of
//! eq. (11)-(14).

use nalgebra::Vector2;

/// Centre of pressure of one foot, measured by its force sensors.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootZmp {
    /// Force-weighted mean of the sensor positions, in the frame the positions
    /// are given in (the origin when the foot is not in contact).
    pub zmp: Vector2<f64>,
    /// Sum of the (non-negative) sensor readings, in N; `AZ_l` / `AZ_r` of eq. (14).
    pub normal_force: f64,
    /// True when `normal_force` reaches the contact threshold.
    pub in_contact: bool,
}

impl FootZmp {
    /// The same reading with the foot counted from `min_force`: a threshold at
    /// or above the one it was measured with, so one reading serves both the
    /// stabilizer's contact and the foot damping's.
    pub fn counted_from(self, min_force: f64) -> FootZmp {
        let in_contact = self.in_contact && self.normal_force >= min_force;
        FootZmp {
            zmp: if in_contact {
                self.zmp
            } else {
                Vector2::zeros()
            },
            in_contact,
            ..self
        }
    }
}

impl Default for FootZmp {
    fn default() -> Self {
        Self {
            zmp: Vector2::zeros(),
            normal_force: 0.0,
            in_contact: false,
        }
    }
}

/// A force reading made safe to sum: sensors cannot pull, and a non-finite
/// reading carries no information, so both count as zero.
fn clean_force(f: f64) -> f64 {
    if f.is_finite() && f > 0.0 {
        f
    } else {
        0.0
    }
}

/// Sum of the usable readings and their moment about the origin: negative or
/// non-finite readings count as zero, sensors at non-finite positions are left out.
fn load(readings: impl Iterator<Item = (f64, [f64; 2])>) -> (f64, [f64; 2]) {
    let mut total = 0.0;
    let mut moment = [0.0; 2];
    for (f, p) in readings {
        let f = clean_force(f);
        if p[0].is_finite() && p[1].is_finite() {
            total += f;
            moment[0] += p[0] * f;
            moment[1] += p[1] * f;
        }
    }
    (total, moment)
}

/// Centre of pressure of normal forces measured at `positions`: their
/// force-weighted mean, in the frame the positions are given in; `None` when
/// no force acts. Any number of sensors (one foot's four, both feet's eight);
/// negative or non-finite readings count as zero and sensors at non-finite
/// positions are left out, as in [`foot_zmp`].
pub fn centre_of_pressure(forces: &[f64], positions: &[[f64; 2]]) -> Option<[f64; 2]> {
    let (total, m) = load(forces.iter().copied().zip(positions.iter().copied()));
    if total > 0.0 && total.is_finite() {
        Some([m[0] / total, m[1] / total])
    } else {
        None
    }
}

/// ZMP of one foot: the force-weighted mean of its sensor positions.
///
/// Negative or non-finite readings count as zero. A foot whose total force is
/// below `min_force` (or zero) is not in contact and its ZMP is the origin,
/// so a lifted foot never yields a ZMP from sensor noise.
pub fn foot_zmp(forces: &[f64; 4], positions: &[Vector2<f64>; 4], min_force: f64) -> FootZmp {
    let (total, m) = load(
        forces
            .iter()
            .copied()
            .zip(positions.iter().map(|p| [p.x, p.y])),
    );
    let in_contact = total > 0.0 && total >= min_force;
    let zmp = if in_contact {
        Vector2::new(m[0] / total, m[1] / total)
    } else {
        Vector2::zeros()
    };
    FootZmp {
        zmp,
        normal_force: total,
        in_contact,
    }
}

/// Weighted ZMP error, eq. (13)-(14) as intended by the text: each foot's
/// error is weighted by that foot's own share of the total normal force.
///
/// `dz_left`, `dz_right` are eq. (11)-(12): desired minus measured ZMP of each
/// foot. The printed eq. (14) puts `AZ_r` in the numerator of the left weight,
/// which would make the lifted foot dominate in single support; here
/// `alpha = AZ_l / (AZ_l + AZ_r)` so the support foot dominates, as the text
/// says. Negative or non-finite forces count as zero; with no force at all the
/// error is zero (the stabilizer then contributes nothing).
pub fn zmp_error(
    dz_left: Vector2<f64>,
    dz_right: Vector2<f64>,
    f_left: f64,
    f_right: f64,
) -> Vector2<f64> {
    let fl = clean_force(f_left);
    let fr = clean_force(f_right);
    let total = fl + fr;
    if total <= 0.0 || !total.is_finite() {
        return Vector2::zeros();
    }
    let alpha = fl / total;
    let mut e = Vector2::zeros();
    // A foot without force contributes nothing, even if its error is garbage.
    if fl > 0.0 {
        e += dz_left * alpha;
    }
    if fr > 0.0 {
        e += dz_right * (1.0 - alpha);
    }
    if e.x.is_finite() && e.y.is_finite() {
        e
    } else {
        Vector2::zeros()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corners() -> [Vector2<f64>; 4] {
        [
            Vector2::new(0.04, -0.02),
            Vector2::new(0.04, 0.02),
            Vector2::new(-0.04, -0.02),
            Vector2::new(-0.04, 0.02),
        ]
    }

    #[test]
    fn equal_forces_give_the_centre() {
        let z = foot_zmp(&[10.0; 4], &corners(), 5.0);
        assert!(z.in_contact);
        assert!((z.normal_force - 40.0).abs() < 1e-12);
        assert!(z.zmp.norm() < 1e-15);
    }

    #[test]
    fn known_forces_give_the_weighted_mean() {
        // 30 N front-right, 10 N front-left, 0 back: x = 0.04,
        // y = (30 * -0.02 + 10 * 0.02) / 40 = -0.01.
        let z = foot_zmp(&[30.0, 10.0, 0.0, 0.0], &corners(), 5.0);
        assert!(z.in_contact);
        assert!((z.zmp.x - 0.04).abs() < 1e-15);
        assert!((z.zmp.y + 0.01).abs() < 1e-15);
        // 1, 2, 3, 4 N: x = 0.04 * (1 + 2 - 3 - 4) / 10 = -0.016,
        // y = 0.02 * (-1 + 2 - 3 + 4) / 10 = 0.004.
        let z = foot_zmp(&[1.0, 2.0, 3.0, 4.0], &corners(), 5.0);
        assert!((z.zmp.x + 0.016).abs() < 1e-15);
        assert!((z.zmp.y - 0.004).abs() < 1e-15);
    }

    #[test]
    fn below_threshold_is_not_in_contact() {
        let z = foot_zmp(&[1.0, 0.0, 0.0, 2.0], &corners(), 5.0);
        assert!(!z.in_contact);
        assert_eq!(z.zmp, Vector2::zeros());
        assert!((z.normal_force - 3.0).abs() < 1e-15);
        // No force at all is never contact, even with a zero threshold.
        let z = foot_zmp(&[0.0; 4], &corners(), 0.0);
        assert!(!z.in_contact);
        assert_eq!(z.zmp, Vector2::zeros());
    }

    #[test]
    fn a_reading_counted_from_a_higher_threshold_is_that_thresholds_reading() {
        for f in [
            [0.0; 4],
            [0.3, 0.2, 0.0, 0.0],
            [1.0, 2.0, 0.5, 0.1],
            [9.0, 1.0, 3.0, 2.0],
        ] {
            for (low, high) in [(1.0, 5.0), (5.0, 5.0), (0.5, 10.0)] {
                let counted = foot_zmp(&f, &corners(), low).counted_from(high);
                assert_eq!(
                    counted,
                    foot_zmp(&f, &corners(), high),
                    "{f:?} {low} {high}"
                );
            }
        }
    }

    #[test]
    fn negative_and_nan_readings_count_as_zero() {
        let z = foot_zmp(&[20.0, -5.0, f64::NAN, 0.0], &corners(), 5.0);
        assert!(z.in_contact);
        assert!((z.normal_force - 20.0).abs() < 1e-15);
        assert!((z.zmp - corners()[0]).norm() < 1e-15);
    }

    #[test]
    fn centre_of_pressure_of_any_number_of_sensors() {
        let p: Vec<[f64; 2]> = corners().iter().map(|c| [c.x, c.y]).collect();
        // One foot: the foot ZMP's mean, without a contact threshold.
        let forces = [1.0, 2.0, 3.0, 4.0];
        let z = foot_zmp(&forces, &corners(), 5.0);
        assert_eq!(centre_of_pressure(&forces, &p), Some([z.zmp.x, z.zmp.y]));
        // Eight sensors: two feet 0.1 m apart in y, 3:1 load: y = 0.075.
        let mut eight = p.clone();
        eight.extend(p.iter().map(|c| [c[0], c[1] + 0.1]));
        let c = centre_of_pressure(&[1.0, 1.0, 1.0, 1.0, 3.0, 3.0, 3.0, 3.0], &eight);
        let c = c.unwrap_or([f64::NAN; 2]);
        assert!(c[0].abs() < 1e-15 && (c[1] - 0.075).abs() < 1e-15, "{c:?}");
        // No load, or only unusable readings: none.
        assert_eq!(centre_of_pressure(&[0.0; 4], &p), None);
        assert_eq!(centre_of_pressure(&[-1.0, f64::NAN, 0.0, 0.0], &p), None);
        assert_eq!(centre_of_pressure(&[], &[]), None);
    }

    #[test]
    fn double_support_equal_forces_average() {
        let e = zmp_error(
            Vector2::new(0.01, -0.02),
            Vector2::new(0.03, 0.04),
            40.0,
            40.0,
        );
        assert!((e - Vector2::new(0.02, 0.01)).norm() < 1e-15);
    }

    #[test]
    fn double_support_unequal_forces_favour_the_loaded_foot() {
        // Left carries 60 N, right 20 N: weights 0.75 and 0.25.
        let e = zmp_error(Vector2::new(0.04, 0.0), Vector2::new(0.0, 0.08), 60.0, 20.0);
        assert!((e - Vector2::new(0.03, 0.02)).norm() < 1e-15);
    }

    #[test]
    fn single_support_uses_only_the_support_foot() {
        let dl = Vector2::new(0.01, 0.02);
        let dr = Vector2::new(-0.03, 0.05);
        assert!((zmp_error(dl, dr, 80.0, 0.0) - dl).norm() < 1e-15);
        assert!((zmp_error(dl, dr, 0.0, 80.0) - dr).norm() < 1e-15);
        // A lifted foot's garbage error is ignored.
        let bad = Vector2::new(f64::NAN, 1.0);
        assert!((zmp_error(bad, dr, 0.0, 80.0) - dr).norm() < 1e-15);
    }

    #[test]
    fn no_force_gives_zero_not_nan() {
        let e = zmp_error(Vector2::new(0.01, 0.02), Vector2::new(0.03, 0.04), 0.0, 0.0);
        assert_eq!(e, Vector2::zeros());
        let e = zmp_error(
            Vector2::new(0.01, 0.02),
            Vector2::new(0.03, 0.04),
            -1.0,
            f64::NAN,
        );
        assert_eq!(e, Vector2::zeros());
    }
}
