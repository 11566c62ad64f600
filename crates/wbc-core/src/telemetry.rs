//! A fixed-size snapshot of one controller step, for logs and plots.

use crate::task::MAX_TASK_DIM;

/// The largest stack, in levels and in tasks: the telemetry reports each task.
pub const MAX_STACK: usize = 12;

/// Everything one step computed, copied out without allocation.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct Telemetry {
    /// Time of the step, s.
    pub t: f64,
    /// Steps run since construction (refused steps excluded).
    pub steps: u64,
    /// Desired CoM (reference, before the stabilizer) in the right-foot frame.
    pub com_desired: [f64; 3],
    /// Measured (kinematic) CoM in the right-foot frame.
    pub com: [f64; 3],
    /// Desired left-foot position in the right-foot frame.
    pub left_foot_desired: [f64; 3],
    /// Left-foot position in the right-foot frame.
    pub left_foot: [f64; 3],
    /// Desired ZMP of each foot (its sole centre), right-foot frame: [left, right].
    pub zmp_desired: [[f64; 2]; 2],
    /// Measured ZMP of each foot, right-foot frame: [left, right].
    pub zmp_measured: [[f64; 2]; 2],
    /// Whole-robot measured ZMP: the feet in contact, weighted by their
    /// normal forces (`crate::support_margin::robot_zmp`), right-foot frame.
    pub zmp: [f64; 2],
    /// Normal force on each sole, N: [left, right].
    pub normal_force: [f64; 2],
    /// Whether each sole is in contact: [left, right].
    pub in_contact: [bool; 2],
    /// Stabilizer: switch, weighted ZMP error (eq. 13), NPID output (eq. 15),
    /// CoM correction (eq. 18), tilt (eq. 20), fade factor.
    pub stabilizer_enabled: bool,
    pub zmp_error: [f64; 2],
    pub stabilizer_u: [f64; 2],
    pub com_correction: [f64; 3],
    pub tilt: [f64; 3],
    pub stabilizer_fade: f64,
    /// Foot damping: each foot's compliance rotation (roll, pitch) in its
    /// sole frame, rad: [left, right].
    pub foot_compliance: [[f64; 2]; 2],
    /// Foot force difference control: the left foot's height offset above
    /// the right one, m.
    pub foot_height_offset: f64,
    /// Errors (before gains) of the configured stack's first task of each of
    /// the paper's operational kinds: relative_frame_pose, com, orientation.
    pub relative_feet_pose_error: [f64; 6],
    pub com_error: [f64; 3],
    pub body_orientation_error: [f64; 3],
    /// Per task, in stack order (`stack_len` of them, named by
    /// `Stack::task_names`): its error before the gain, the first
    /// `task_rows[k]` entries of `task_errors[k]` (0 rows for a joint-space
    /// task, whose nq-long error shows only as its norm), its norm, its level.
    pub task_errors: [[f64; MAX_TASK_DIM]; MAX_STACK],
    pub task_rows: [usize; MAX_STACK],
    pub task_error_norms: [f64; MAX_STACK],
    pub task_levels: [usize; MAX_STACK],
    /// Tasks in the stack.
    pub stack_len: usize,
    /// Levels in the stack.
    pub level_count: usize,
    /// Stability margins (section 2.2.3): current stance interval and run minimum, m.
    pub mx: f64,
    pub my: f64,
    pub mx_min: f64,
    pub my_min: f64,
    /// The same run minima with stance from `feet.zmp_min_force`, as the
    /// robot's own ZMP measurement counts a foot, m.
    pub mx_min_robot: f64,
    pub my_min_robot: f64,
    /// The robot's ZMP's distance inside its support polygon (the pads of the
    /// feet in contact), now and its run minimum, m (`crate::support_margin`).
    pub support_margin: f64,
    pub support_margin_min: f64,
    /// The command was cut to the speed bound or the joint limits.
    pub clamped: bool,
    /// Joints whose measured q was outside their limits (the command brings them back).
    pub q_outside_limits: usize,
    /// Largest |q_cmd - q| of the step.
    pub max_joint_step: f64,
    /// Times the stack was solved this step (once, plus once per joint locked at a limit).
    pub resolutions: usize,
}
