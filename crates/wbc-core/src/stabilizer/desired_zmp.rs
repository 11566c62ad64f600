//! The desired ZMP of eq. (11)-(12): where each foot's centre of pressure
//! should be. The paper puts it at each foot's centre; while the CoM reference
//! itself moves (a sway, a sine) that makes the stabilizer fight the reference,
//! so by default it is the cart-table ZMP of the CoM reference.

use nalgebra::{Point3, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use crate::reference::ReferenceSample;

/// Gravity of the cart-table model (m/s^2).
pub const GRAVITY: f64 = 9.81;

/// Where the desired ZMP of each foot is taken from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum DesiredZmp {
    /// The cart-table ZMP `c - (h/g) c''` of the CoM reference, seen from
    /// each foot as the support, kept inside the support polygon: a perfectly
    /// tracked feasible reference gets no correction.
    #[default]
    Reference,
    /// The centre of each sole, as printed (section 2.2.1).
    FootCentre,
}

/// Cart-table ZMP of the CoM reference with one foot as the fixed support,
/// from three samples one period apart (`dt`), in the right-sole frame.
///
/// The support foot's frame is the one fixed in the world, so the CoM's
/// acceleration and height are taken there: seen from the right sole while
/// the right foot swings, the reference's CoM moves with the frame, not with
/// the robot. The point is then placed about the CoM as seen from the right
/// sole, so that both feet give the same point whenever neither moves.
/// Returns `None` when the height above the support sole is not positive.
pub fn cart_table_zmp(
    samples: [&ReferenceSample; 3],
    dt: f64,
    left_support: bool,
) -> Option<Vector2<f64>> {
    // The CoM of each sample in the support foot's frame.
    let in_support = |s: &ReferenceSample| -> Vector3<f64> {
        if left_support {
            s.left_in_right
                .inverse_transform_point(&Point3::from(s.com))
                .coords
        } else {
            s.com
        }
    };
    let [prev, cur, next] = samples.map(in_support);
    let h = cur.z;
    if !(h.is_finite() && h > 0.0 && dt.is_finite() && dt > 0.0) {
        return None;
    }
    let acc = (next - 2.0 * cur + prev) / (dt * dt);
    let acc_in_right = if left_support {
        samples[1].left_in_right.rotation * acc
    } else {
        acc
    };
    let p = samples[1].com.xy() - acc_in_right.xy() * (h / GRAVITY);
    p.iter().all(|x| x.is_finite()).then_some(p)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Isometry3, Translation3, UnitQuaternion};

    fn sample(left_x: f64, com: Vector3<f64>) -> ReferenceSample {
        ReferenceSample {
            left_in_right: Isometry3::from_parts(
                Translation3::new(left_x, 0.09, 0.0),
                UnitQuaternion::identity(),
            ),
            com,
            body: UnitQuaternion::identity(),
        }
    }

    #[test]
    fn a_still_com_has_its_zmp_below_it() {
        let s = sample(0.0, Vector3::new(0.01, 0.045, 0.27));
        for left in [false, true] {
            let p = cart_table_zmp([&s, &s, &s], 1e-3, left).expect("height > 0");
            assert!((p - Vector2::new(0.01, 0.045)).norm() < 1e-15);
        }
    }

    #[test]
    fn an_accelerating_com_moves_the_zmp_the_other_way() {
        // c.x = t^2 (acceleration 2 m/s^2) at h = 0.2: p.x = c.x - 0.2 * 2 / g.
        let dt = 1e-3;
        let s = |t: f64| sample(0.0, Vector3::new(t * t, 0.0, 0.2));
        let (a, b, c) = (s(0.1 - dt), s(0.1), s(0.1 + dt));
        let p = cart_table_zmp([&a, &b, &c], dt, false).expect("height > 0");
        assert!((p.x - (0.01 - 0.4 / GRAVITY)).abs() < 1e-9, "{p}");
    }

    #[test]
    fn the_support_foot_frame_removes_the_swinging_frame_motion() {
        // The right foot swings (x of the left foot seen from it goes from
        // 0.03 to -0.03 as t^2); the CoM is still above the left foot, so in
        // the right frame it moves with the frame: its ZMP with the left
        // foot as support is right below it, with the right foot it is not.
        let dt = 1e-3;
        let s = |t: f64| {
            let lx = 0.03 - t * t;
            sample(lx, Vector3::new(lx, 0.09, 0.25))
        };
        let (a, b, c) = (s(0.2 - dt), s(0.2), s(0.2 + dt));
        let left = cart_table_zmp([&a, &b, &c], dt, true).expect("height > 0");
        assert!((left - Vector2::new(b.com.x, 0.09)).norm() < 1e-9, "{left}");
        let right = cart_table_zmp([&a, &b, &c], dt, false).expect("height > 0");
        assert!((right.x - (b.com.x + 0.25 * 2.0 / GRAVITY)).abs() < 1e-9);
    }

    #[test]
    fn no_height_no_zmp() {
        let s = sample(0.0, Vector3::new(0.0, 0.0, 0.0));
        assert_eq!(cart_table_zmp([&s, &s, &s], 1e-3, false), None);
    }
}
