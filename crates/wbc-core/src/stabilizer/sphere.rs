//! Spherical projection of the NPID output, eq. (18), and the body tilt that
//! follows it, eq. (20).
//!
//! The CoM is pictured on a sphere of radius `h_CoM` centred on the centre of
//! the support polygon; the NPID output `u_Z` is an arc length on that sphere.

use nalgebra::{Vector2, Vector3};

/// Largest angle on the sphere, per axis (Assumption 1: tilt below 45 deg).
/// With both angles within it, `sin^2 + sin^2 <= 1` and the root of eq. (18)
/// is real.
pub const MAX_SPHERE_ANGLE: f64 = std::f64::consts::FRAC_PI_4;

/// `u` clamped so that each angle `u / h` stays within [`MAX_SPHERE_ANGLE`];
/// `None` when `h` is not a positive finite height or `u` is not finite.
fn clamped(u: Vector2<f64>, h: f64) -> Option<Vector2<f64>> {
    if !(h.is_finite() && h > 0.0 && u.x.is_finite() && u.y.is_finite()) {
        return None;
    }
    let lim = h * MAX_SPHERE_ANGLE;
    Some(Vector2::new(u.x.clamp(-lim, lim), u.y.clamp(-lim, lim)))
}

/// CoM correction `eps_SP` of eq. (18), to be added to the CoM error (eq. 19).
///
/// With `theta_x = u_x / h`, `theta_y = u_y / h`:
/// `eps_SP = (h sin theta_x, h sin theta_y, h (sqrt(1 - sin^2 theta_x - sin^2 theta_y) - 1))`.
/// The x and y rows are the paper's. The printed z row,
/// `h cos(u_x/2h + u_y/2h - 1)`, is `h cos(1) != 0` at `u = 0`; the row used
/// here is the one that puts the corrected CoM (top of the sphere plus the
/// correction) exactly on the sphere of radius `h` and vanishes at `u = 0`,
/// which is what the text and Fig. 7 describe. Each angle is clamped to 45 deg
/// (Assumption 1) and the radicand to `>= 0`, so the root is always real.
/// A non-positive or non-finite `h`, or a non-finite `u`, gives zero.
pub fn spherical_projection(u: Vector2<f64>, h: f64) -> Vector3<f64> {
    let Some(u) = clamped(u, h) else {
        return Vector3::zeros();
    };
    // `libm`'s sines (as the kinematics'): the same bits on every platform.
    let sx = libm::sin(u.x / h);
    let sy = libm::sin(u.y / h);
    let cz = (1.0 - sx * sx - sy * sy).max(0.0).sqrt();
    Vector3::new(h * sx, h * sy, h * (cz - 1.0))
}

/// Body orientation increment of eq. (20), as a rotation vector
/// `(roll, pitch, 0)` to add to the body orientation error.
///
/// The body follows the sphere's radius (Fig. 6). A `+x` CoM correction leans
/// the trunk forward, which is a positive rotation about `+y`:
/// `pitch = atan2(u_x, h)`. A `+y` correction leans it to the left, which is a
/// negative rotation about `+x`: `roll = -atan2(u_y, h)`. The printed eq. (20)
/// adds `+atan2(u_y, h)` to the roll, which with x forward, y left, z up would
/// lean the trunk away from the CoM shift. Yaw is unchanged. `u` is clamped as
/// in [`spherical_projection`]; a bad `h` or `u` gives zero.
pub fn tilt_compensation(u: Vector2<f64>, h: f64) -> Vector3<f64> {
    let Some(u) = clamped(u, h) else {
        return Vector3::zeros();
    };
    // `libm`'s, as in `spherical_projection`.
    Vector3::new(-libm::atan2(u.y, h), libm::atan2(u.x, h), 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Rotation3;

    const H: f64 = 0.28;

    #[test]
    fn zero_input_gives_zero_correction_and_tilt() {
        assert_eq!(spherical_projection(Vector2::zeros(), H), Vector3::zeros());
        assert_eq!(tilt_compensation(Vector2::zeros(), H), Vector3::zeros());
    }

    #[test]
    fn corrected_com_stays_on_the_sphere() {
        let top = Vector3::new(0.0, 0.0, H);
        for &(ux, uy) in &[
            (0.01, 0.0),
            (0.0, -0.02),
            (0.03, 0.04),
            (-0.1, 0.07),
            (0.2, -0.2),
            (5.0, 5.0),
        ] {
            let c = spherical_projection(Vector2::new(ux, uy), H);
            assert!(((top + c).norm() - H).abs() < 1e-12, "u = ({ux}, {uy})");
            assert!(c.z <= 0.0);
        }
    }

    #[test]
    fn hand_computed_projection() {
        // u_x = h * pi/6: x = h sin(30 deg) = h / 2, z = h (cos 30 deg - 1).
        let c = spherical_projection(Vector2::new(H * std::f64::consts::FRAC_PI_6, 0.0), H);
        assert!((c.x - H / 2.0).abs() < 1e-15);
        assert!(c.y.abs() < 1e-15);
        assert!((c.z - H * (3f64.sqrt() / 2.0 - 1.0)).abs() < 1e-15);
        // Small input: the correction is u - u^3 / (6 h^2) to third order,
        // and z is -|u|^2 / (2 h) to second order.
        let c = spherical_projection(Vector2::new(1e-4, -2e-4), H);
        assert!((c.x - (1e-4 - 1e-12 / (6.0 * H * H))).abs() < 1e-17);
        assert!((c.y - (-2e-4 + 8e-12 / (6.0 * H * H))).abs() < 1e-17);
        assert!((c.z + (1e-8 + 4e-8) / (2.0 * H)).abs() < 1e-13);
    }

    #[test]
    fn clamp_keeps_the_root_real_at_45_degrees() {
        let c = spherical_projection(Vector2::new(10.0, -10.0), H);
        let s = std::f64::consts::FRAC_1_SQRT_2;
        assert!((c.x - H * s).abs() < 1e-12);
        assert!((c.y + H * s).abs() < 1e-12);
        assert!((c.z + H).abs() < 1e-7);
        assert!(c.iter().all(|v| v.is_finite()));
    }

    #[test]
    fn bad_height_or_input_gives_zero() {
        let u = Vector2::new(0.01, 0.01);
        assert_eq!(spherical_projection(u, 0.0), Vector3::zeros());
        assert_eq!(spherical_projection(u, -1.0), Vector3::zeros());
        assert_eq!(spherical_projection(u, f64::NAN), Vector3::zeros());
        assert_eq!(
            tilt_compensation(Vector2::new(f64::NAN, 0.0), H),
            Vector3::zeros()
        );
    }

    #[test]
    fn tilt_signs_follow_the_sphere_radius() {
        // Forward correction: positive pitch; the trunk's z axis leans to +x.
        let t = tilt_compensation(Vector2::new(0.02, 0.0), H);
        assert!((t.y - (0.02f64).atan2(H)).abs() < 1e-15);
        assert_eq!(t.x, 0.0);
        assert_eq!(t.z, 0.0);
        let z = Rotation3::new(t) * Vector3::z();
        assert!(z.x > 0.0 && z.y.abs() < 1e-15);
        // Leftward correction: negative roll; the trunk's z axis leans to +y.
        let t = tilt_compensation(Vector2::new(0.0, 0.03), H);
        assert!((t.x + (0.03f64).atan2(H)).abs() < 1e-15);
        assert_eq!(t.y, 0.0);
        let z = Rotation3::new(t) * Vector3::z();
        assert!(z.y > 0.0 && z.x.abs() < 1e-15);
        // Hand value: u_x = h gives 45 deg clamped to pi/4 * h -> atan(pi/4).
        let t = tilt_compensation(Vector2::new(-H, 0.0), H);
        assert!((t.y + (std::f64::consts::FRAC_PI_4).atan()).abs() < 1e-15);
    }

    #[test]
    fn tilt_leans_toward_the_corrected_com() {
        // The trunk axis and the sphere's radius through the corrected CoM
        // lean the same way on both axes.
        let u = Vector2::new(0.03, -0.02);
        let c = Vector3::new(0.0, 0.0, H) + spherical_projection(u, H);
        let z = Rotation3::new(tilt_compensation(u, H)) * Vector3::z();
        assert!(z.x * c.x > 0.0);
        assert!(z.y * c.y > 0.0);
    }
}
