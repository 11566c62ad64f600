//! SO(3) exponential and logarithm, used by every orientation error (eq. 3, 7).

use nalgebra::{Isometry3, IsometryMatrix3, Matrix3, Rotation3, Vector3};

/// Rotation of angle |w| about w (Rodrigues).
pub fn exp(w: &Vector3<f64>) -> Rotation3<f64> {
    Rotation3::from_scaled_axis(*w)
}

/// Rotation vector of `r`, angle in [0, pi]; stable near 0 and near pi.
pub fn log(r: &Rotation3<f64>) -> Vector3<f64> {
    let m = r.matrix();
    let cos = ((m.trace() - 1.0) * 0.5).clamp(-1.0, 1.0);
    // `libm`'s functions (as the kinematics' sines): compiled with the step,
    // the same bits on every platform.
    let angle = libm::acos(cos);
    let v = Vector3::new(
        m[(2, 1)] - m[(1, 2)],
        m[(0, 2)] - m[(2, 0)],
        m[(1, 0)] - m[(0, 1)],
    );
    if angle < 1e-6 {
        // sin(a)/a ~ 1 - a^2/6: first-order accurate to 1e-13 here.
        return v * (0.5 * (1.0 + angle * angle / 6.0));
    }
    if std::f64::consts::PI - angle < 1e-4 {
        // Near pi the antisymmetric part vanishes: read the axis from R + I.
        let b = (m + Matrix3::identity()) * 0.5;
        let (i, _) = (0..3)
            .map(|k| (k, b[(k, k)]))
            .fold((0, f64::MIN), |acc, x| if x.1 > acc.1 { x } else { acc });
        let mut axis = b.column(i).into_owned() / b[(i, i)].max(0.0).sqrt().max(1e-300);
        axis /= axis.norm().max(1e-300);
        // Fix the sign from the small antisymmetric part when there is one.
        if axis.dot(&v) < 0.0 {
            axis = -axis;
        }
        return axis * angle;
    }
    v * (angle / (2.0 * libm::sin(angle)))
}

/// Orientation error driving `current` towards `desired`, as a rotation vector in
/// the frame both are expressed in: log(R_d R^T), so that the angular velocity
/// w = e (per control period) closes it to first order.
pub fn orientation_error(desired: &Rotation3<f64>, current: &Rotation3<f64>) -> Vector3<f64> {
    log(&(desired * current.inverse()))
}

/// Pose error driving `current` towards `desired`: the translation difference
/// and the [`orientation_error`], both in the frame the two poses are expressed in.
/// `current` as the kinematics give it (a rotation matrix).
pub fn pose_error(
    desired: &Isometry3<f64>,
    current: &IsometryMatrix3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let dp = desired.translation.vector - current.translation.vector;
    let dr = orientation_error(&desired.rotation.to_rotation_matrix(), &current.rotation);
    (dp, dr)
}

/// `pose` with its rotation as a matrix.
pub fn matrix_form(pose: &Isometry3<f64>) -> IsometryMatrix3<f64> {
    IsometryMatrix3::from_parts(pose.translation, pose.rotation.to_rotation_matrix())
}

/// Skew-symmetric matrix `[v]x`, with `[v]x u = v x u`.
pub fn hat(v: &Vector3<f64>) -> Matrix3<f64> {
    Matrix3::new(0.0, -v.z, v.y, v.z, 0.0, -v.x, -v.y, v.x, 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn rng_vec(seed: &mut u64) -> Vector3<f64> {
        let mut next = || crate::testing::signed_draw(seed);
        Vector3::new(next(), next(), next())
    }

    #[test]
    fn log_inverts_exp() {
        let mut s = 7u64;
        for _ in 0..1000 {
            let w = rng_vec(&mut s) * 1.8;
            assert!((log(&exp(&w)) - w).norm() < 1e-10, "w = {w}");
        }
    }

    #[test]
    fn log_near_zero_and_pi() {
        let small = Vector3::new(1e-9, -2e-9, 3e-9);
        assert!((log(&exp(&small)) - small).norm() < 1e-18);
        for axis in [
            Vector3::x(),
            Vector3::y(),
            Vector3::new(1.0, 2.0, -0.5).normalize(),
        ] {
            for a in [std::f64::consts::PI - 1e-7, std::f64::consts::PI - 1e-3] {
                let w = axis * a;
                assert!((log(&exp(&w)) - w).norm() < 1e-6, "{w}");
            }
        }
    }

    #[test]
    fn orientation_error_is_zero_at_target_and_closes_to_first_order() {
        let mut s = 3u64;
        for _ in 0..100 {
            let rd = exp(&rng_vec(&mut s));
            let r = exp(&(rng_vec(&mut s) * 0.3)) * rd;
            let e = orientation_error(&rd, &r);
            assert!(orientation_error(&rd, &rd).norm() < 1e-12);
            // Applying the error as a world-frame rotation reaches the target.
            let r2 = exp(&e) * r;
            assert!((r2.matrix() - rd.matrix()).norm() < 1e-9);
        }
    }

    #[test]
    fn hat_is_cross_product() {
        let a = Vector3::new(0.3, -1.2, 2.0);
        let b = Vector3::new(-0.7, 0.1, 0.4);
        assert!((hat(&a) * b - a.cross(&b)).norm() < 1e-15);
    }
}
