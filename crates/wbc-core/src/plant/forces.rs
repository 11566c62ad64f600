//! The reduced plant's force model: the cart-table ZMP turned into the 8
//! force-sensor readings that the controller measures.
//!
//! Everything here is a pure function of the CoM position and acceleration,
//! the feet's placements, the sensors' positions and the mass. Positions are
//! in the reference frame (the right-foot sole frame, x forward, y left, z up,
//! ground at z = 0). The 8 forces are in the controller's order: left foot
//! channels 0-3, then right foot channels 0-3; per-foot pairs are
//! `[left, right]` as in the controller's telemetry.

/// Standard gravity, m/s^2.
pub const G: f64 = 9.81;

/// Why the plant refused its input.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum PlantError {
    #[error("{foot} foot: the 4 force sensors must sit at the corners of a rectangle aligned with the sensor frame")]
    NotRectangle { foot: &'static str },
    #[error("mass must be positive and finite, got {0}")]
    BadMass(f64),
    #[error("non-finite {0} given to the plant")]
    NonFinite(&'static str),
}

/// One foot: where its sensor frame is, and its 4 sensors in that frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FootPlacement {
    /// Origin of the foot's sensor frame in the reference frame (x, y), m.
    pub origin: [f64; 2],
    /// Rotation of the sensor frame about z, rad.
    pub yaw: f64,
    /// Sensor positions (x, y) in the sensor frame, m: the corners of a
    /// rectangle aligned with the frame, in any order.
    pub fsr: [[f64; 2]; 4],
}

/// A foot with its sensor rectangle worked out (see [`Feet::new`]).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Foot {
    placement: FootPlacement,
    /// Rectangle bounds in the sensor frame.
    lo: [f64; 2],
    hi: [f64; 2],
    /// For each sensor, whether it is on the high side in x, in y.
    high: [[bool; 2]; 4],
}

impl Foot {
    fn new(placement: FootPlacement, name: &'static str) -> Result<Self, PlantError> {
        let bad = PlantError::NotRectangle { foot: name };
        let p = &placement.fsr;
        if p.iter().flatten().any(|v| !v.is_finite()) || !placement.yaw.is_finite() {
            return Err(PlantError::NonFinite("sensor position"));
        }
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for s in p {
            for a in 0..2 {
                lo[a] = lo[a].min(s[a]);
                hi[a] = hi[a].max(s[a]);
            }
        }
        let size = (hi[0] - lo[0]).max(hi[1] - lo[1]);
        if hi[0] - lo[0] <= 0.0 || hi[1] - lo[1] <= 0.0 {
            return Err(bad);
        }
        let tol = 1e-9 * size.max(1.0);
        let mut high = [[false; 2]; 4];
        for (i, s) in p.iter().enumerate() {
            for a in 0..2 {
                if (s[a] - hi[a]).abs() <= tol {
                    high[i][a] = true;
                } else if (s[a] - lo[a]).abs() > tol {
                    return Err(bad);
                }
            }
        }
        // The four corners, each once.
        for (i, h) in high.iter().enumerate() {
            if high[..i].contains(h) {
                return Err(bad);
            }
        }
        Ok(Self {
            placement,
            lo,
            hi,
            high,
        })
    }

    fn local_of(&self, p: &[f64; 2]) -> [f64; 2] {
        let (s, c) = self.placement.yaw.sin_cos();
        let d = [
            p[0] - self.placement.origin[0],
            p[1] - self.placement.origin[1],
        ];
        [c * d[0] + s * d[1], -s * d[0] + c * d[1]]
    }

    fn world_of(&self, p: &[f64; 2]) -> [f64; 2] {
        let (s, c) = self.placement.yaw.sin_cos();
        [
            self.placement.origin[0] + c * p[0] - s * p[1],
            self.placement.origin[1] + s * p[0] + c * p[1],
        ]
    }

    /// Centre of the sensor rectangle, in the reference frame.
    fn centre(&self) -> [f64; 2] {
        self.world_of(&[
            0.5 * (self.lo[0] + self.hi[0]),
            0.5 * (self.lo[1] + self.hi[1]),
        ])
    }

    /// Corner forces that put `force` at `cop` (reference frame): bilinear
    /// weights over the rectangle, the CoP clamped into it first. Returns the
    /// forces and the CoP actually reproduced.
    fn split(&self, force: f64, cop: &[f64; 2]) -> ([f64; 4], [f64; 2], bool) {
        let local = self.local_of(cop);
        let mut w = [0.0; 2];
        let mut clamped = false;
        let mut reproduced = [0.0; 2];
        for a in 0..2 {
            let v = local[a].clamp(self.lo[a], self.hi[a]);
            clamped |= v != local[a];
            reproduced[a] = v;
            w[a] = (v - self.lo[a]) / (self.hi[a] - self.lo[a]);
        }
        let mut forces = [0.0; 4];
        for (f, high) in forces.iter_mut().zip(&self.high) {
            let wx = if high[0] { w[0] } else { 1.0 - w[0] };
            let wy = if high[1] { w[1] } else { 1.0 - w[1] };
            *f = force * wx * wy;
        }
        (forces, self.world_of(&reproduced), clamped)
    }

    /// Sensor positions in the reference frame.
    fn sensors_world(&self) -> [[f64; 2]; 4] {
        let p = &self.placement.fsr;
        [
            self.world_of(&p[0]),
            self.world_of(&p[1]),
            self.world_of(&p[2]),
            self.world_of(&p[3]),
        ]
    }
}

/// Both feet, checked once.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Feet {
    right: Foot,
    left: Foot,
}

impl Feet {
    /// Checks that each foot's sensors form a rectangle.
    pub fn new(left: FootPlacement, right: FootPlacement) -> Result<Self, PlantError> {
        Ok(Self {
            left: Foot::new(left, "left")?,
            right: Foot::new(right, "right")?,
        })
    }

    /// The 8 sensor positions in the reference frame (left 0-3, right 4-7).
    pub fn sensors(&self) -> [[f64; 2]; 8] {
        let l = self.left.sensors_world();
        let r = self.right.sensors_world();
        [l[0], l[1], l[2], l[3], r[0], r[1], r[2], r[3]]
    }

    /// Centres of the sensor rectangles, `[left, right]`.
    pub fn centres(&self) -> [[f64; 2]; 2] {
        [self.left.centre(), self.right.centre()]
    }
}

/// The plant's output for one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlantOutput {
    /// Normal forces, N: left channels 0-3, then right channels 0-3.
    pub forces: [f64; 8],
    /// The ZMP asked for (cart-table plus bias), reference frame.
    pub zmp: [f64; 2],
    /// The ZMP the forces reproduce (differs from `zmp` when clamped).
    pub zmp_reproduced: [f64; 2],
    /// Each foot's centre of pressure, `[left, right]` (NaN for an unloaded foot).
    pub cop: [[f64; 2]; 2],
    /// Share of the weight on the left foot, 0..1.
    pub left_share: f64,
    /// Whether a CoP had to be clamped into its sensor rectangle.
    pub clamped: bool,
}

/// The cart-table ZMP: `c_xy - (c_z / g) * c''_xy` (ground at z = 0).
pub fn cart_table_zmp(com: &[f64; 3], com_acc: &[f64; 3]) -> [f64; 2] {
    [
        com[0] - com[2] / G * com_acc[0],
        com[1] - com[2] / G * com_acc[1],
    ]
}

/// The 8 sensor forces of a robot of `mass` whose CoM is at `com` with
/// acceleration `com_acc`, on `feet` (those in `contact`, `[left, right]`),
/// with `zmp_bias` added to the ZMP.
///
/// The weight `m g` is shared between the feet by the position of the ZMP
/// between the two rectangle centres (projected on the segment joining them,
/// so that a ZMP beyond a foot's centre is single support on that foot); both
/// feet's CoPs keep the ZMP's offset across that segment, which makes the
/// force-weighted mean of the CoPs the ZMP. Within a foot, the force goes to
/// the 4 corners by bilinear weights (all non-negative, summing to the foot's
/// force, with the CoP as their mean), the CoP clamped into the rectangle.
/// The forces always sum to `m g`.
pub fn fsr_forces(
    com: &[f64; 3],
    com_acc: &[f64; 3],
    feet: &Feet,
    mass: f64,
    zmp_bias: &[f64; 2],
    contact: [bool; 2],
) -> Result<PlantOutput, PlantError> {
    if !(mass.is_finite() && mass > 0.0) {
        return Err(PlantError::BadMass(mass));
    }
    for (what, v) in [
        ("CoM", com.as_slice()),
        ("CoM acceleration", com_acc.as_slice()),
        ("ZMP bias", zmp_bias.as_slice()),
    ] {
        if v.iter().any(|x| !x.is_finite()) {
            return Err(PlantError::NonFinite(what));
        }
    }
    let ct = cart_table_zmp(com, com_acc);
    let zmp = [ct[0] + zmp_bias[0], ct[1] + zmp_bias[1]];
    Ok(distribute_on(&zmp, feet, mass * G, contact))
}

/// Distributes `weight` onto the 8 sensors so that it acts at `zmp`; see
/// [`fsr_forces`], which checks what this takes unchecked.
pub(crate) fn distribute(zmp: &[f64; 2], feet: &Feet, weight: f64) -> PlantOutput {
    let [sl, sr] = feet.centres();
    let d = [sl[0] - sr[0], sl[1] - sr[1]];
    let dd = d[0] * d[0] + d[1] * d[1];
    let lambda = if dd > 0.0 {
        (((zmp[0] - sr[0]) * d[0] + (zmp[1] - sr[1]) * d[1]) / dd).clamp(0.0, 1.0)
    } else {
        0.5
    };
    // CoPs: the ZMP moved along the segment to each foot.
    let cop_r = [zmp[0] - lambda * d[0], zmp[1] - lambda * d[1]];
    let cop_l = [
        zmp[0] + (1.0 - lambda) * d[0],
        zmp[1] + (1.0 - lambda) * d[1],
    ];
    let f_l = lambda * weight;
    let f_r = weight - f_l;
    let (fr, cr, clamped_r) = feet.right.split(f_r, &cop_r);
    let (fl, cl, clamped_l) = feet.left.split(f_l, &cop_l);
    let zmp_reproduced = [
        (f_r * cr[0] + f_l * cl[0]) / weight,
        (f_r * cr[1] + f_l * cl[1]) / weight,
    ];
    let unloaded = [f64::NAN; 2];
    PlantOutput {
        forces: [fl[0], fl[1], fl[2], fl[3], fr[0], fr[1], fr[2], fr[3]],
        zmp: *zmp,
        zmp_reproduced,
        cop: [
            if f_l > 0.0 { cl } else { unloaded },
            if f_r > 0.0 { cr } else { unloaded },
        ],
        left_share: lambda,
        // A clamp on an unloaded foot changes nothing.
        clamped: (clamped_r && f_r > 0.0) || (clamped_l && f_l > 0.0),
    }
}

/// [`distribute`] over the feet in `contact` (`[left, right]`): with one foot
/// down, all of `weight` goes to it, at the ZMP (clamped into its sensors).
pub(crate) fn distribute_on(
    zmp: &[f64; 2],
    feet: &Feet,
    weight: f64,
    contact: [bool; 2],
) -> PlantOutput {
    let single = |foot: &Foot, left: bool| {
        let (f, c, clamped) = foot.split(weight, zmp);
        let z = [0.0; 4];
        let (fl, fr) = if left { (f, z) } else { (z, f) };
        let unloaded = [f64::NAN; 2];
        PlantOutput {
            forces: [fl[0], fl[1], fl[2], fl[3], fr[0], fr[1], fr[2], fr[3]],
            zmp: *zmp,
            zmp_reproduced: c,
            cop: if left { [c, unloaded] } else { [unloaded, c] },
            left_share: if left { 1.0 } else { 0.0 },
            clamped,
        }
    };
    match contact {
        [true, false] => single(&feet.left, true),
        [false, true] => single(&feet.right, false),
        _ => distribute(zmp, feet, weight),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::stabilizer::centre_of_pressure as cop_of;

    /// HOAP-3's sensors (`[feet]` of models/hoap3.toml) with the feet side by
    /// side, in the right-foot sole frame.
    fn hoap3_feet() -> Feet {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../models/hoap3.toml");
        let feet = match crate::ControllerConfig::from_toml_file(path) {
            Ok(cfg) => cfg.feet,
            Err(e) => panic!("{e}"),
        };
        let right = FootPlacement {
            origin: [-0.014, 0.005],
            yaw: 0.0,
            fsr: feet.right_fsr,
        };
        let left = FootPlacement {
            origin: [-0.014, 0.083],
            yaw: 0.0,
            fsr: feet.left_fsr,
        };
        match Feet::new(left, right) {
            Ok(f) => f,
            Err(e) => panic!("{e}"),
        }
    }

    fn check(out: &PlantOutput, feet: &Feet, weight: f64) {
        let sum: f64 = out.forces.iter().sum();
        assert!(
            (sum - weight).abs() < 1e-9 * weight,
            "sum {sum} vs {weight}"
        );
        assert!(out.forces.iter().all(|&f| f >= 0.0), "{:?}", out.forces);
        // The ZMP of the 8 forces is the one reproduced.
        let zmp = cop_of(&out.forces, &feet.sensors()).unwrap_or([f64::NAN; 2]);
        for a in 0..2 {
            assert!(
                (zmp[a] - out.zmp_reproduced[a]).abs() < 1e-12,
                "{zmp:?} vs {:?}",
                out.zmp_reproduced
            );
        }
    }

    #[test]
    fn sensor_rectangles_are_centred_on_the_soles() {
        let [l, r] = hoap3_feet().centres();
        assert!(r[0].abs() < 1e-12 && r[1].abs() < 1e-12, "{r:?}");
        assert!(l[0].abs() < 1e-12 && (l[1] - 0.088).abs() < 1e-12, "{l:?}");
    }

    #[test]
    fn static_com_between_the_feet_splits_evenly() -> Result<(), PlantError> {
        let feet = hoap3_feet();
        let mass = 8.8;
        let out = fsr_forces(
            &[0.0, 0.044, 0.3],
            &[0.0; 3],
            &feet,
            mass,
            &[0.0; 2],
            [true; 2],
        )?;
        check(&out, &feet, mass * G);
        assert!((out.left_share - 0.5).abs() < 1e-12);
        assert!(!out.clamped);
        for f in out.forces {
            assert!((f - mass * G / 8.0).abs() < 1e-9, "{:?}", out.forces);
        }
        Ok(())
    }

    #[test]
    fn reproduces_the_zmp_and_each_foot_cop() -> Result<(), PlantError> {
        let feet = hoap3_feet();
        let mass = 8.8;
        // Accelerating forwards and to the left moves the ZMP back and right.
        let com = [0.01, 0.03, 0.3];
        let acc = [1.0, 0.5, 0.0];
        let out = fsr_forces(&com, &acc, &feet, mass, &[0.002, -0.001], [true; 2])?;
        let expected = [0.01 - 0.3 / G * 1.0 + 0.002, 0.03 - 0.3 / G * 0.5 - 0.001];
        assert!((out.zmp[0] - expected[0]).abs() < 1e-12);
        assert!((out.zmp[1] - expected[1]).abs() < 1e-12);
        assert!(!out.clamped);
        check(&out, &feet, mass * G);
        for a in 0..2 {
            assert!((out.zmp_reproduced[a] - out.zmp[a]).abs() < 1e-12);
        }
        // Each foot's own CoP, from its own 4 sensors.
        let sensors = feet.sensors();
        for (foot, range) in [(0, 0..4), (1, 4..8)] {
            // [left, right], as the forces.
            let cop = cop_of(&out.forces[range.clone()], &sensors[range]).unwrap_or([f64::NAN; 2]);
            for (c, expected) in cop.iter().zip(&out.cop[foot]) {
                assert!((c - expected).abs() < 1e-12);
            }
        }
        // The share follows the ZMP between the sole centres (0 .. 0.088).
        assert!((out.left_share - out.zmp[1] / 0.088).abs() < 1e-12);
        Ok(())
    }

    #[test]
    fn zmp_beyond_a_foot_is_single_support() -> Result<(), PlantError> {
        let feet = hoap3_feet();
        let out = distribute(&[0.01, -0.01], &feet, 100.0);
        check(&out, &feet, 100.0);
        assert_eq!(out.left_share, 0.0);
        assert!(out.forces[..4].iter().all(|&f| f == 0.0), "left unloaded");
        assert!(!out.clamped);
        assert!((out.cop[1][0] - 0.01).abs() < 1e-12 && (out.cop[1][1] + 0.01).abs() < 1e-12);
        assert!(out.cop[0][0].is_nan(), "unloaded foot has no CoP");
        Ok(())
    }

    #[test]
    fn zmp_outside_the_sensors_is_clamped_but_weight_is_kept() {
        let feet = hoap3_feet();
        let out = distribute(&[0.2, 0.044], &feet, 86.0);
        assert!(out.clamped);
        check(&out, &feet, 86.0);
        // Clamped to the front edge of both rectangles (x = 0.0415).
        assert!((out.zmp_reproduced[0] - 0.0415).abs() < 1e-12);
    }

    #[test]
    fn yawed_feet_keep_the_cop() {
        let base = hoap3_feet();
        let mut right = base.right.placement;
        let mut left = base.left.placement;
        right.yaw = -0.17;
        left.yaw = 0.17;
        left.origin = [0.02, 0.09];
        let feet = match Feet::new(left, right) {
            Ok(f) => f,
            Err(e) => panic!("{e}"),
        };
        let [l, r] = feet.centres();
        let zmp = [0.3 * r[0] + 0.7 * l[0] + 0.003, 0.3 * r[1] + 0.7 * l[1]];
        let out = distribute(&zmp, &feet, 50.0);
        assert!(!out.clamped);
        check(&out, &feet, 50.0);
        assert!((out.zmp_reproduced[0] - zmp[0]).abs() < 1e-12);
        assert!((out.zmp_reproduced[1] - zmp[1]).abs() < 1e-12);
    }

    #[test]
    fn bad_inputs_are_refused() {
        let base = hoap3_feet();
        let mut left = base.left.placement;
        left.fsr[3] = [0.0, 0.0];
        assert_eq!(
            Feet::new(left, base.right.placement),
            Err(PlantError::NotRectangle { foot: "left" })
        );
        let mut right = base.right.placement;
        right.fsr[1] = right.fsr[0];
        assert!(Feet::new(base.left.placement, right).is_err());
        assert_eq!(
            fsr_forces(&[0.0; 3], &[0.0; 3], &base, 0.0, &[0.0; 2], [true; 2]),
            Err(PlantError::BadMass(0.0))
        );
        assert_eq!(
            fsr_forces(
                &[f64::NAN, 0.0, 0.3],
                &[0.0; 3],
                &base,
                1.0,
                &[0.0; 2],
                [true; 2]
            ),
            Err(PlantError::NonFinite("CoM"))
        );
    }
}
