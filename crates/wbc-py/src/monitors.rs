//! The per-step tests of the MuJoCo plant's monitors, on MuJoCo's arrays:
//! `wbc.foot_events.FootEdgeMonitor` (sole plates on the ground, centre of
//! pressure on the pad rectangle's edge, onsets and durations) and
//! `wbc.fall.FallDetector` (non-finite state, waist height, trunk tilt,
//! forbidden contacts). The Python classes hold the set-up and the API; the
//! arithmetic here is theirs, in the same order, in f64.

use numpy::ndarray::{ArrayView1, ArrayView2};
use numpy::{PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyIndexError;
use pyo3::prelude::*;
use wbc_core::stabilizer::centre_of_pressure;

/// Python's `min(a, b)` of two floats: `b` only when it is smaller.
fn py_min(a: f64, b: f64) -> f64 {
    if b < a {
        b
    } else {
        a
    }
}

/// Python's `max(a, b)` of two floats: `b` only when it is larger.
fn py_max(a: f64, b: f64) -> f64 {
    if b > a {
        b
    } else {
        a
    }
}

/// The active contacts' geom pairs and distances, checked against each other
/// and against the number of geoms.
pub(crate) fn contacts(
    geom: &PyReadonlyArray2<'_, i32>,
    dist: &PyReadonlyArray1<'_, f64>,
    ngeom: usize,
) -> PyResult<Vec<(usize, usize, f64)>> {
    let g = geom.as_array();
    let d = dist.as_array();
    let shape = g.shape();
    if shape[1] != 2 || shape[0] != d.len() {
        return Err(crate::errors::argument_error(format!(
            "contact geom (n, 2) and dist (n,) expected, got ({}, {}) and ({},)",
            shape[0],
            shape[1],
            d.len()
        )));
    }
    let id = |v: i32| -> PyResult<usize> {
        usize::try_from(v)
            .ok()
            .filter(|&i| i < ngeom)
            .ok_or_else(|| PyIndexError::new_err(format!("geom id {v} out of range 0..{ngeom}")))
    };
    let mut out = Vec::with_capacity(d.len());
    for (row, &dist) in g.rows().into_iter().zip(d.iter()) {
        out.push((id(row[0])?, id(row[1])?, dist));
    }
    Ok(out)
}

/// A pad's position in its sole frame, `None` when not finite.
type Pad = Option<(f64, f64)>;

/// One kind of foot-edge state of one foot for a step: its time, and an onset
/// when it starts more than `debounce` after it last ended.
#[allow(clippy::too_many_arguments)]
fn account_state(
    now: bool,
    before: bool,
    since_off: &mut f64,
    onsets: &mut u64,
    time: &mut f64,
    dt: f64,
    debounce: f64,
) {
    if now {
        *time += dt;
        if !before && *since_off >= debounce {
            *onsets += 1;
        }
        *since_off = 0.0;
    } else {
        *since_off += dt;
    }
}

/// The state of `wbc.foot_events.FootEdgeMonitor`: its per-step test and counts.
///
/// `robot` tells per geom whether it is the robot's, `plates` the sole plate
/// geom of each foot (left, right), `pads` per foot the pads' positions (x, y)
/// or `None` where not finite, `bounds` per foot the pad rectangle's
/// (lo_x, lo_y, hi_x, hi_y); `dt` the time per update [s], `min_load` the
/// load below which a foot is not loaded [N], `tolerance` the distance to the
/// edge that counts as on it [m], `debounce` the gap below which leaving and
/// re-entering a state is one event [s].
#[pyclass(name = "FootEdgeCore", module = "wbc")]
pub struct PyFootEdgeCore {
    robot: Vec<bool>,
    /// Per geom: a bit per foot whose plate it is.
    plate_bits: Vec<u8>,
    /// Per foot the pads' positions, NaN where not finite (left out of the
    /// centre of pressure, as the core's `centre_of_pressure` does).
    pads: [Vec<[f64; 2]>; 2],
    bounds: [[f64; 4]; 2],
    dt: f64,
    min_load: f64,
    tolerance: f64,
    debounce: f64,
    plate_on: [bool; 2],
    edge_on: [bool; 2],
    since_off: [[f64; 2]; 2],
    plate_contacts: [u64; 2],
    edge_rotations: [u64; 2],
    plate_time: [f64; 2],
    edge_time: [f64; 2],
}

impl PyFootEdgeCore {
    pub(crate) fn plates(&self, contacts: &[(usize, usize, f64)]) -> [bool; 2] {
        let mut out = [false, false];
        for &(g1, g2, dist) in contacts {
            if dist > 0.0 {
                continue;
            }
            let mut bits = 0u8;
            if !self.robot[g2] {
                bits |= self.plate_bits[g1];
            }
            if !self.robot[g1] {
                bits |= self.plate_bits[g2];
            }
            for (row, on) in out.iter_mut().enumerate() {
                if bits & (1 << row) != 0 {
                    *on = true;
                }
            }
        }
        out
    }

    fn edges(&self, forces: &PyReadonlyArray2<'_, f64>) -> PyResult<[bool; 2]> {
        let f = forces.as_array();
        let n = self.pads[0].len();
        if f.shape() != [2, n] {
            return Err(crate::errors::argument_error(format!(
                "forces of shape (2, {n}) expected, got ({}, {})",
                f.shape()[0],
                f.shape()[1]
            )));
        }
        let rows: Vec<Vec<f64>> = f.rows().into_iter().map(|r| r.to_vec()).collect();
        Ok(self.edges_of([&rows[0], &rows[1]]))
    }

    /// The edge test of each foot's readings (one per pad).
    pub(crate) fn edges_of(&self, loads: [&[f64]; 2]) -> [bool; 2] {
        let mut out = [false, false];
        for (row, forces) in loads.into_iter().enumerate() {
            // The same rule as the robot's ZMP: negative or non-finite readings count as zero.
            let positive: f64 = forces.iter().filter(|&&x| x > 0.0).sum();
            let loaded = positive >= self.min_load;
            if !loaded {
                continue;
            }
            let Some([px, py]) = centre_of_pressure(forces, &self.pads[row]) else {
                continue;
            };
            let [lo_x, lo_y, hi_x, hi_y] = self.bounds[row];
            let m = py_min(py_min(py_min(px - lo_x, hi_x - px), py - lo_y), hi_y - py);
            out[row] = py_max(0.0, m) <= self.tolerance;
        }
        out
    }

    /// The number of pads per foot.
    pub(crate) fn pads_per_foot(&self) -> usize {
        self.pads[0].len()
    }

    /// The number of geoms of the model.
    pub(crate) fn ngeom(&self) -> usize {
        self.robot.len()
    }

    pub(crate) fn account(&mut self, plates: [bool; 2], edges: [bool; 2]) {
        let (dt, debounce) = (self.dt, self.debounce);
        for row in 0..2 {
            let since = &mut self.since_off[row];
            account_state(
                plates[row],
                self.plate_on[row],
                &mut since[0],
                &mut self.plate_contacts[row],
                &mut self.plate_time[row],
                dt,
                debounce,
            );
            account_state(
                edges[row],
                self.edge_on[row],
                &mut since[1],
                &mut self.edge_rotations[row],
                &mut self.edge_time[row],
                dt,
                debounce,
            );
        }
        self.plate_on = plates;
        self.edge_on = edges;
    }
}

#[pymethods]
impl PyFootEdgeCore {
    #[new]
    #[allow(clippy::too_many_arguments)]
    fn new(
        robot: Vec<bool>,
        plates: Vec<usize>,
        pads: Vec<Vec<Pad>>,
        bounds: Vec<[f64; 4]>,
        dt: f64,
        min_load: f64,
        tolerance: f64,
        debounce: f64,
    ) -> PyResult<Self> {
        let mut plate_bits = vec![0u8; robot.len()];
        if plates.len() > 2 {
            return Err(crate::errors::argument_error(
                "at most one plate per foot (2)",
            ));
        }
        for (row, &g) in plates.iter().enumerate() {
            let bits = plate_bits.get_mut(g).ok_or_else(|| {
                PyIndexError::new_err(format!("plate geom {g} out of range 0..{}", robot.len()))
            })?;
            *bits |= 1 << row;
        }
        let (Ok(pads), Ok(bounds)) = (
            <[Vec<Pad>; 2]>::try_from(pads),
            <[[f64; 4]; 2]>::try_from(bounds),
        ) else {
            return Err(crate::errors::argument_error(
                "pads and bounds of two feet expected",
            ));
        };
        if pads[0].len() != pads[1].len() {
            return Err(crate::errors::argument_error("both feet need as many pads"));
        }
        let pads = pads.map(|foot| {
            foot.into_iter()
                .map(|p| p.map_or([f64::NAN; 2], |(x, y)| [x, y]))
                .collect()
        });
        let mut core = Self {
            robot,
            plate_bits,
            pads,
            bounds,
            dt,
            min_load,
            tolerance,
            debounce,
            plate_on: [false; 2],
            edge_on: [false; 2],
            since_off: [[0.0; 2]; 2],
            plate_contacts: [0; 2],
            edge_rotations: [0; 2],
            plate_time: [0.0; 2],
            edge_time: [0.0; 2],
        };
        core.reset();
        Ok(core)
    }

    /// Forget every event (a new run).
    fn reset(&mut self) {
        self.plate_on = [false; 2];
        self.edge_on = [false; 2];
        self.since_off = [[f64::INFINITY; 2]; 2];
        self.plate_contacts = [0; 2];
        self.edge_rotations = [0; 2];
        self.plate_time = [0.0; 2];
        self.edge_time = [0.0; 2];
    }

    /// Whether each sole plate touches a world geom, from the active contacts.
    fn plates_touching(
        &self,
        geom: PyReadonlyArray2<'_, i32>,
        dist: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<[bool; 2]> {
        Ok(self.plates(&contacts(&geom, &dist, self.robot.len())?))
    }

    /// Whether each loaded foot has its centre of pressure on the pad rectangle's edge.
    fn on_edge(&self, forces: PyReadonlyArray2<'_, f64>) -> PyResult<[bool; 2]> {
        self.edges(&forces)
    }

    /// Account one step from the active contacts and the FSR readings (2, n).
    fn update(
        &mut self,
        geom: PyReadonlyArray2<'_, i32>,
        dist: PyReadonlyArray1<'_, f64>,
        forces: PyReadonlyArray2<'_, f64>,
    ) -> PyResult<()> {
        let plates = self.plates(&contacts(&geom, &dist, self.robot.len())?);
        let edges = self.edges(&forces)?;
        self.account(plates, edges);
        Ok(())
    }

    /// Account one step from its plate and edge states.
    fn account_states(&mut self, plates: [bool; 2], edges: [bool; 2]) {
        self.account(plates, edges);
    }

    /// The counts: plate onsets, edge onsets, plate time, edge time, per foot.
    #[allow(clippy::type_complexity)]
    fn counts(&self) -> ([u64; 2], [u64; 2], [f64; 2], [f64; 2]) {
        (
            self.plate_contacts,
            self.edge_rotations,
            self.plate_time,
            self.edge_time,
        )
    }
}

/// The per-step test of `wbc.fall.FallDetector`.
///
/// `waist` is the body whose height and tilt are checked, `robot` per geom
/// whether it is the robot's, `allowed` per geom whether it may touch the world.
#[pyclass(name = "FallCore", module = "wbc", frozen)]
pub struct PyFallCore {
    waist: usize,
    robot: Vec<bool>,
    allowed: Vec<bool>,
}

/// MuJoCo's qpos, qvel, xpos and xmat.
pub(crate) type MjState<'a> = (
    ArrayView1<'a, f64>,
    ArrayView1<'a, f64>,
    ArrayView2<'a, f64>,
    ArrayView2<'a, f64>,
);

/// A fall test's hit: kind, value, robot geom, world geom (see `check`).
pub(crate) type FallHit = (u8, f64, i64, i64);

impl PyFallCore {
    /// `check` on MuJoCo's arrays and (ground height, minimum waist height,
    /// maximum tilt); the contacts are read only when the other tests pass.
    pub(crate) fn test(
        &self,
        (qpos, qvel, xpos, xmat): MjState<'_>,
        (ground_height, min_waist_height, max_trunk_tilt): (f64, f64, f64),
        contacts: impl FnOnce() -> PyResult<Vec<(usize, usize, f64)>>,
    ) -> PyResult<Option<FallHit>> {
        let squares = qpos.iter().chain(qvel.iter()).fold(0.0, |s, v| s + v * v);
        if !squares.is_finite() {
            let sum = qpos.iter().sum::<f64>() + qvel.iter().sum::<f64>();
            if !sum.is_finite() {
                return Ok(Some((0, f64::NAN, -1, -1)));
            }
        }
        let (Some(&z), Some(&zz)) = (xpos.get([self.waist, 2]), xmat.get([self.waist, 8])) else {
            return Err(PyIndexError::new_err(format!(
                "body {} out of xpos {:?} or xmat {:?}",
                self.waist,
                xpos.shape(),
                xmat.shape()
            )));
        };
        let height = z - ground_height;
        if height < min_waist_height {
            return Ok(Some((1, height, -1, -1)));
        }
        let tilt = py_min(1.0, py_max(-1.0, zz)).acos();
        if tilt > max_trunk_tilt {
            return Ok(Some((2, tilt, -1, -1)));
        }
        Ok(self
            .first_forbidden(&contacts()?)
            .map(|(r, w)| (3, f64::NAN, r as i64, w as i64)))
    }
}

#[pymethods]
impl PyFallCore {
    #[new]
    fn new(waist: usize, robot: Vec<bool>, allowed: Vec<bool>) -> PyResult<Self> {
        if robot.len() != allowed.len() {
            return Err(crate::errors::argument_error(
                "robot and allowed need one entry per geom",
            ));
        }
        Ok(Self {
            waist,
            robot,
            allowed,
        })
    }

    /// The first fall criterion that holds, or `None`: `(0, nan, -1, -1)` a
    /// non-finite state, `(1, height, -1, -1)` the waist too low, `(2, tilt, -1, -1)`
    /// the trunk tilted too far, `(3, nan, robot geom, world geom)` a forbidden contact.
    #[allow(clippy::too_many_arguments)]
    fn check(
        &self,
        qpos: PyReadonlyArray1<'_, f64>,
        qvel: PyReadonlyArray1<'_, f64>,
        xpos: PyReadonlyArray2<'_, f64>,
        xmat: PyReadonlyArray2<'_, f64>,
        geom: PyReadonlyArray2<'_, i32>,
        dist: PyReadonlyArray1<'_, f64>,
        ground_height: f64,
        min_waist_height: f64,
        max_trunk_tilt: f64,
    ) -> PyResult<Option<FallHit>> {
        let limits = (ground_height, min_waist_height, max_trunk_tilt);
        let state = (
            qpos.as_array(),
            qvel.as_array(),
            xpos.as_array(),
            xmat.as_array(),
        );
        self.test(state, limits, || contacts(&geom, &dist, self.robot.len()))
    }

    /// The first active contact (robot geom, world geom) not allowed, or `None`.
    fn forbidden_contact(
        &self,
        geom: PyReadonlyArray2<'_, i32>,
        dist: PyReadonlyArray1<'_, f64>,
    ) -> PyResult<Option<(usize, usize)>> {
        Ok(self.first_forbidden(&contacts(&geom, &dist, self.robot.len())?))
    }
}

impl PyFallCore {
    /// The first touching contact between a robot geom and a world geom,
    /// neither of them allowed: (robot geom, world geom).
    fn first_forbidden(&self, contacts: &[(usize, usize, f64)]) -> Option<(usize, usize)> {
        contacts.iter().find_map(|&(g1, g2, dist)| {
            // Apart only when the distance says so (a NaN one counts as touching).
            let apart = dist > 0.0;
            let forbidden = !self.allowed[g1]
                && !self.allowed[g2]
                && !apart
                && self.robot[g1] != self.robot[g2];
            forbidden.then(|| if self.robot[g1] { (g1, g2) } else { (g2, g1) })
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn min_and_max_keep_pythons_order_with_nan() {
        // Python: min(nan, 1.0) is nan, min(1.0, nan) is 1.0; max likewise.
        assert!(py_min(f64::NAN, 1.0).is_nan());
        assert_eq!(py_min(1.0, f64::NAN), 1.0);
        assert!(py_max(f64::NAN, 0.0).is_nan());
        assert_eq!(py_max(0.0, f64::NAN), 0.0);
        assert_eq!(py_max(-1.0, 2.0), 2.0);
        assert_eq!(py_min(-1.0, 2.0), -1.0);
    }

    #[test]
    fn chatter_within_the_debounce_is_one_onset() {
        let pads = vec![Some((0.0, 0.0)); 4];
        let mut core = PyFootEdgeCore::new(
            vec![false, true],
            vec![1],
            vec![pads.clone(), pads],
            vec![[0.0; 4]; 2],
            0.01,
            1.0,
            0.002,
            0.1,
        )
        .expect("a valid core");
        let on = [true, false];
        let off = [false, false];
        for states in [[on; 3], [off; 3], [on; 3]] {
            for s in states {
                core.account(s, s);
            }
        }
        for _ in 0..20 {
            core.account(off, off);
        }
        core.account(on, on);
        assert_eq!(core.plate_contacts, [2, 0]);
        assert_eq!(core.edge_rotations, [2, 0]);
        assert_eq!(core.plate_time[1], 0.0);
        assert!((core.plate_time[0] - 0.07).abs() < 1e-12);
        core.reset();
        assert_eq!(core.counts(), ([0; 2], [0; 2], [0.0; 2], [0.0; 2]));
    }
}
