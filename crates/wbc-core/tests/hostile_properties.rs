//! Random and hostile models, configurations and step inputs: each gives an
//! error naming the problem, or a finite command inside the limits.

mod common;

use common::{hoap3, hostile_f64, inside_limits as inside};

use proptest::prelude::*;
use wbc_core::{Controller, Model};

/// Cases per property: enough to find the campaign's failures, seconds in CI.
const CASES: u32 = 256;

proptest! {
    #![proptest_config(common::proptest_config(CASES, 13))]

    #[test]
    fn hostile_steps_give_an_error_or_a_command_inside_the_limits(
        steps in prop::collection::vec(
            (prop::collection::vec(hostile_f64(), 0..40),
             prop::collection::vec(hostile_f64(), 0..10),
             hostile_f64()),
            1..12),
    ) {
        let (model, cfg) = hoap3();
        let nq = model.nq();
        let mut ctrl = Controller::new(model.clone(), cfg).expect("controller");
        for (k, (mut q, mut f, t)) in steps.into_iter().enumerate() {
            // Half the steps with the right lengths, so that the solver runs.
            if k % 2 == 0 {
                q.resize(nq, 0.3);
                f.resize(8, 10.0);
            }
            let held = ctrl.command().to_vec();
            match ctrl.step(&q, &f, t) {
                Ok(cmd) => prop_assert!(inside(&model, cmd), "{cmd:?}"),
                Err(e) => {
                    prop_assert!(!e.to_string().is_empty());
                    prop_assert_eq!(ctrl.command(), held.as_slice());
                }
            }
            prop_assert!(ctrl.command().iter().all(|x| x.is_finite()));
        }
    }

    #[test]
    fn hostile_solver_settings_are_refused_or_give_commands_inside_the_limits(
        // Each setting hostile half the time, the file's own value otherwise, so
        // that many cases get past validation and step.
        damping in prop::option::weighted(0.5, hostile_f64()),
        max_joint_velocity in prop::option::weighted(0.5, hostile_f64()),
        limit_margin in prop::option::weighted(0.5, hostile_f64()),
        limit_time in prop::option::weighted(0.5, hostile_f64()),
        dt in prop::option::weighted(0.5, hostile_f64()),
        gain in prop::option::weighted(0.5, hostile_f64()),
        comfort in prop::option::weighted(0.5, hostile_f64()),
        q in prop::collection::vec(-3.0..3.0f64, 40),
    ) {
        let (model, mut cfg) = hoap3();
        let set = |field: &mut f64, v: Option<f64>| *field = v.unwrap_or(*field);
        set(&mut cfg.solver.damping, damping);
        set(&mut cfg.solver.max_joint_velocity, max_joint_velocity);
        set(&mut cfg.solver.limit_margin, limit_margin);
        set(&mut cfg.solver.limit_time, limit_time);
        set(&mut cfg.dt, dt);
        set(&mut cfg.gains.com, gain);
        if let Some(c) = comfort {
            cfg.joints.comfort.insert("R_LFE_R_KN_joint".into(), c);
        }
        match Controller::new(model.clone(), cfg) {
            Err(e) => prop_assert!(e.to_string().contains("config field"), "{e}"),
            Ok(mut ctrl) => {
                let mut q = q[..model.nq()].to_vec();
                for k in 0..5 {
                    let cmd = ctrl.step(&q, &[10.0; 8], k as f64 * 1e-3).expect("valid inputs");
                    prop_assert!(inside(&model, cmd), "{cmd:?}");
                    q = cmd.to_vec();
                }
            }
        }
    }

    #[test]
    fn random_trees_with_hostile_numbers_are_refused_or_loaded(
        seed in any::<u64>(),
        n in 1usize..12,
        edits in prop::collection::vec((0usize..4000, hostile_f64()), 0..4),
    ) {
        let mut text = common::random_urdf(seed, n);
        // Overwrite numbers of the document with hostile ones.
        for (at, v) in edits {
            let quotes: Vec<usize> = text.match_indices("=\"").map(|(i, _)| i + 2).collect();
            let Some(&start) = quotes.get(at % quotes.len().max(1)) else { continue };
            let end = start + text[start..].find('"').unwrap_or(0);
            text.replace_range(start..end, &format!("{v:e}"));
        }
        match Model::from_urdf_str(&text) {
            Err(e) => prop_assert!(!e.to_string().is_empty()),
            Ok(model) => {
                prop_assert!(model.total_mass().is_finite());
                prop_assert!(model.lower_limits().iter().zip(model.upper_limits()).all(|(l, h)| l <= h));
            }
        }
    }
}
