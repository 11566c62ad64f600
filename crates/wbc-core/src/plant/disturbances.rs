//! The disturbances the reduced plant applies (the `[disturbances]` of a
//! scenario file): a CoM offset, a payload, a tilted ground, sensor noise.

/// A small deterministic normal generator (SplitMix64 and Box-Muller), so
/// that a seed gives the same noise everywhere.
#[derive(Debug, Clone)]
pub struct Noise {
    state: u64,
    spare: Option<f64>,
}

impl Noise {
    pub fn new(seed: u64) -> Self {
        Self {
            state: seed,
            spare: None,
        }
    }

    fn uniform(&mut self) -> f64 {
        self.state = self.state.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.state;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        // In (0, 1]: never 0, for the logarithm.
        ((z >> 11) as f64 + 1.0) / (1u64 << 53) as f64
    }

    pub fn normal(&mut self) -> f64 {
        if let Some(s) = self.spare.take() {
            return s;
        }
        let r = (-2.0 * self.uniform().ln()).sqrt();
        let a = std::f64::consts::TAU * self.uniform();
        self.spare = Some(r * a.sin());
        r * a.cos()
    }
}

/// A ground seen tilted: `deg` (roll, pitch, degrees) reached from `start`
/// (s) over `ramp` (s; 0: at once).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct GroundTilt {
    pub deg: [f64; 2],
    pub start: f64,
    pub ramp: f64,
}

impl GroundTilt {
    /// Roll and pitch at time `t`, rad.
    pub fn at(&self, t: f64) -> [f64; 2] {
        let share = if t < self.start {
            0.0
        } else if self.ramp > 0.0 {
            ((t - self.start) / self.ramp).min(1.0)
        } else {
            1.0
        };
        self.deg.map(|a| (a * share).to_radians())
    }
}

/// The disturbances the plant applies (see the scenario schema).
#[derive(Debug, Clone, Default)]
pub struct PlantDisturbances {
    /// Added to the model's CoM, ground frame, m.
    pub com_offset: [f64; 3],
    /// Extra mass (kg), its link (`None`: the right sole frame) and its
    /// position in that frame (m).
    pub payload: Option<(f64, Option<String>, [f64; 3])>,
    /// Force-sensor noise: generator and standard deviation (N).
    pub noise: Option<(Noise, f64)>,
    /// The ground's tilt, seen as a ZMP bias `h tan(angle)` per axis.
    pub tilt: GroundTilt,
}

/// Largest payload mass, kg.
pub const MAX_PAYLOAD_KG: f64 = 1e6;
/// Largest force-noise standard deviation, N.
pub const MAX_NOISE_N: f64 = 1e6;
/// Latest tilt start and longest tilt ramp, s.
pub const MAX_TILT_TIME_S: f64 = 1e9;
/// Largest CoM offset or payload position entry, m: a URDF origin's bound.
pub const MAX_OFFSET_M: f64 = crate::urdf::MAX_LENGTH;
/// Ground tilts stay below a right angle, degrees.
pub const MAX_TILT_DEG: f64 = 90.0;

impl PlantDisturbances {
    /// The first field outside the plant's bounds, and why: beyond them (1e300
    /// is finite) the forces overflow and every step is refused for a force
    /// channel, not for the disturbance that made it.
    pub fn check(&self) -> Result<(), (&'static str, String)> {
        let near = |v: &[f64]| v.iter().all(|x| x.abs() <= MAX_OFFSET_M);
        let within = |x: f64, hi: f64| (0.0..=hi).contains(&x);
        if !near(&self.com_offset) {
            return Err(("com_offset", "must be finite, within ±1e4 m".into()));
        }
        if let Some((mass, _, position)) = &self.payload {
            if !within(*mass, MAX_PAYLOAD_KG) {
                return Err(("payload.mass", format!("{mass} is not in [0, 1e6] kg")));
            }
            if !near(position) {
                return Err(("payload.position", "must be finite, within ±1e4 m".into()));
            }
        }
        if let Some((_, std)) = &self.noise {
            if !within(*std, MAX_NOISE_N) {
                return Err(("sensor_noise.std_n", format!("{std} is not in [0, 1e6] N")));
            }
        }
        if !self.tilt.deg.iter().all(|d| d.abs() < MAX_TILT_DEG) {
            return Err(("ground_tilt_deg", "must be within (-90, 90) degrees".into()));
        }
        for (field, v) in [
            ("tilt_start", self.tilt.start),
            ("tilt_ramp", self.tilt.ramp),
        ] {
            if !within(v, MAX_TILT_TIME_S) {
                return Err((field, format!("{v} is not in [0, 1e9] s")));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn noise_is_seeded_and_standard() {
        let mut a = Noise::new(7);
        let mut b = Noise::new(7);
        let xs: Vec<f64> = (0..20_000).map(|_| a.normal()).collect();
        assert!(xs
            .iter()
            .zip((0..20_000).map(|_| b.normal()))
            .all(|(x, y)| *x == y));
        let mean = xs.iter().sum::<f64>() / xs.len() as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / xs.len() as f64;
        assert!(
            mean.abs() < 0.03 && (var - 1.0).abs() < 0.05,
            "{mean} {var}"
        );
    }

    #[test]
    fn the_tilt_ramps_from_its_start() {
        let tilt = GroundTilt {
            deg: [12.0, -2.0],
            start: 1.0,
            ramp: 12.0,
        };
        assert_eq!(tilt.at(0.5), [0.0, 0.0]);
        let half = tilt.at(7.0);
        assert!((half[0] - 6f64.to_radians()).abs() < 1e-15, "{half:?}");
        assert_eq!(tilt.at(100.0), [12f64.to_radians(), (-2f64).to_radians()]);
        let at_once = GroundTilt { ramp: 0.0, ..tilt };
        assert_eq!(at_once.at(1.0)[0], 12f64.to_radians());
    }

    #[test]
    fn disturbances_beyond_the_plant_are_named() {
        let ok = PlantDisturbances {
            com_offset: [1e4, 0.0, 0.0],
            payload: Some((1e6, None, [0.0, -1e4, 0.0])),
            noise: Some((Noise::new(1), 1e6)),
            tilt: GroundTilt {
                deg: [89.0, -89.0],
                start: 1e9,
                ramp: 0.0,
            },
        };
        assert_eq!(ok.check(), Ok(()));
        let field = |edit: fn(&mut PlantDisturbances)| {
            let mut d = ok.clone();
            edit(&mut d);
            d.check().expect_err("refused").0
        };
        assert_eq!(field(|d| d.com_offset[2] = 1.7e308), "com_offset");
        assert_eq!(field(|d| d.com_offset[0] = f64::NAN), "com_offset");
        assert_eq!(
            field(|d| d.payload = Some((-1.0, None, [0.0; 3]))),
            "payload.mass"
        );
        assert_eq!(
            field(|d| d.payload = Some((1e300, None, [0.0; 3]))),
            "payload.mass"
        );
        assert_eq!(
            field(|d| d.payload = Some((1.0, None, [0.0, 0.0, f64::INFINITY]))),
            "payload.position"
        );
        assert_eq!(
            field(|d| d.noise = Some((Noise::new(1), f64::NAN))),
            "sensor_noise.std_n"
        );
        assert_eq!(field(|d| d.tilt.deg[1] = 90.0), "ground_tilt_deg");
        assert_eq!(field(|d| d.tilt.start = -1.0), "tilt_start");
        assert_eq!(field(|d| d.tilt.ramp = 2e9), "tilt_ramp");
    }
}
