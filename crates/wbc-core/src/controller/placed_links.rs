//! The links a step places: the frames it reads (the feet's, the sensors',
//! the tasks'), the links with mass (the CoM's), and their ancestors. The
//! others (a hand's tip, a camera, a wrist with nothing heavy beyond it) are
//! left out of the forward kinematics, as Pinocchio places only the frames it
//! is asked for.

use crate::controller::StepError;
use crate::model::Model;
use crate::stabilizer::FootFrames;
use crate::stack::Stack;

/// Which links the step places, marked again whenever the frames the stack
/// reads change.
#[derive(Debug, Clone)]
pub(crate) struct PlacedLinks {
    placed: Vec<bool>,
    /// The links marked, in the model's placement order (parents first).
    order: Vec<usize>,
    /// The stack's revision the marks were last checked for.
    marked_for: Option<u64>,
    /// The frames the stack read then, in its order, and whether it said
    /// (false: it may read any frame), so that a task handed out by
    /// `task_mut` every period, its frames unchanged, costs one comparison
    /// rather than the marks.
    read: Vec<usize>,
    known: bool,
    /// Whether `read` holds them all (false: more than its room, made with
    /// the controller); an incomplete record never matches.
    complete: bool,
}

impl PlacedLinks {
    pub(crate) fn new(model: &Model) -> Self {
        PlacedLinks {
            placed: vec![true; model.links.len()],
            order: Vec::with_capacity(model.links.len()),
            marked_for: None,
            // Room for a frame per link: more only for a stack that reads
            // frames twice over.
            read: Vec::with_capacity(model.links.len()),
            known: false,
            complete: false,
        }
    }

    /// The links to place for `stack` as it is now, parents first (no
    /// allocation while the frames the stack reads stay as they were: the
    /// marks and the list are rewritten in place, and only after they
    /// changed).
    ///
    /// A stack built for another model, reading a frame the model lacks,
    /// or out of its shape rules (`Stack::misshapen`), is refused, here where the frames are read again after a
    /// change, before a task indexes past the placements; it is checked
    /// again at the next step.
    pub(crate) fn update(
        &mut self,
        model: &Model,
        feet: &FootFrames,
        stack: &Stack,
    ) -> Result<&[usize], StepError> {
        if self.marked_for != Some(stack.revision()) {
            if let Some((other, stack_frames)) = stack.other_model(model) {
                self.marked_for = None;
                return Err(StepError::StackOfAnotherModel {
                    stack_model: other.to_string(),
                    stack_frames,
                    model: model.name.clone(),
                    frames: model.nframes(),
                });
            }
            if let Some((at, reason)) = stack.misshapen() {
                self.marked_for = None;
                return Err(StepError::InvalidStack { at, reason });
            }
            if !self.reads_the_same(stack) {
                if let Some((task, frame)) = stack.unknown_frame(model.nframes()) {
                    self.marked_for = None;
                    return Err(StepError::UnknownFrame {
                        task: task.to_string(),
                        frame,
                        frames: model.nframes(),
                    });
                }
                self.mark(model, feet, stack);
                let placed = &self.placed;
                self.order.clear();
                let marked = model.placement_order.iter().filter(|&&i| placed[i]);
                self.order.extend(marked);
            }
            self.marked_for = Some(stack.revision());
        }
        Ok(&self.order)
    }

    /// Whether `stack` reads the frames the marks were made for, in the same
    /// order; if not, they are kept for the next comparison.
    fn reads_the_same(&mut self, stack: &Stack) -> bool {
        let mut i = 0;
        let mut same = true;
        let known = stack.frames_read(|f| {
            same &= self.read.get(i) == Some(&f.0);
            i += 1;
        });
        let recorded = self.marked_for.is_some() && self.complete;
        if recorded && known == self.known && same && i == self.read.len() {
            return true;
        }
        // Kept within the room made with the controller (no allocation in
        // a step): a stack reading more frames than that leaves a partial
        // record, which never matches, so it is marked again at each change.
        self.read.clear();
        let room = self.read.capacity();
        let mut complete = true;
        stack.frames_read(|f| {
            if self.read.len() < room {
                self.read.push(f.0);
            } else {
                complete = false;
            }
        });
        self.known = known;
        self.complete = complete;
        false
    }

    fn mark(&mut self, model: &Model, feet: &FootFrames, stack: &Stack) {
        let placed = &mut self.placed;
        placed.fill(false);
        let mut set = |i: usize| {
            if let Some(p) = placed.get_mut(i) {
                *p = true;
            }
        };
        if !stack.frames_read(|f| set(f.0)) {
            placed.fill(true);
            return;
        }
        for f in [feet.right, feet.left, feet.right_sensors, feet.left_sensors] {
            set(f.0);
        }
        for (p, link) in placed.iter_mut().zip(&model.links) {
            *p |= link.mass != 0.0;
        }
        // Parents precede their children: one pass from the leaves up.
        for i in (1..placed.len()).rev() {
            if let (true, Some(parent)) = (placed[i], model.links[i].parent) {
                placed[parent] = true;
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use nalgebra::DMatrixViewMut;

    use crate::controller::Controller;
    use crate::model::{FrameId, Model};
    use crate::task::{FrameTask, FrameTaskKind, Task, TaskContext};

    fn hoap3() -> Controller {
        let (model, cfg) = crate::testing::hoap3();
        Controller::new(model, cfg).expect("controller")
    }

    fn hand_task(c: &Controller, frame: FrameId) -> FrameTask {
        let target = nalgebra::Isometry3::identity();
        FrameTask::new(frame, FrameTaskKind::Position, target, c.model.nq())
    }

    fn left_out(c: &mut Controller) -> Vec<String> {
        let order = c
            .placed
            .update(&c.model, c.contact.frames(), &c.stack)
            .expect("known frames")
            .to_vec();
        // The list is the marks, in the placement order.
        let marked = c.model.placement_order.iter().copied();
        let want: Vec<usize> = marked.filter(|&i| c.placed.placed[i]).collect();
        assert_eq!(order, want);
        let names: Vec<&str> = c.model.frame_names().collect();
        let mut out: Vec<String> = names
            .iter()
            .enumerate()
            .filter(|(i, _)| !order.contains(i))
            .map(|(_, n)| n.to_string())
            .collect();
        out.sort();
        out
    }

    #[test]
    fn hoap3_leaves_out_the_links_its_step_never_reads() {
        let mut c = hoap3();
        // The head's and hands' frames, the IMU, and the wrists: no task
        // reads them and no mass hangs beyond them.
        let want = [
            "EYE",
            "HEAD",
            "IMU",
            "LEYE",
            "L_GRIP",
            "L_HAND",
            "L_HAND_TIP",
            "L_WR",
            "REYE",
            "R_GRIP",
            "R_HAND",
            "R_HAND_TIP",
            "R_WR",
        ];
        assert_eq!(left_out(&mut c), want);
        // A hand task places its frame and the wrist it hangs from; taken out
        // again, they are left out again.
        let tip = c.model.frame("R_HAND_TIP").expect("frame");
        let h = c
            .insert_task(3, "hand", hand_task(&c, tip), 0.01)
            .expect("inserted");
        let out = left_out(&mut c);
        assert!(!out.iter().any(|n| n == "R_HAND_TIP"), "{out:?}");
        assert_eq!(out.len(), want.len() - 1);
        assert!(c.stack_mut().remove(h.id()));
        assert_eq!(left_out(&mut c), want);
    }

    /// A task of a kind that does not say which frames it reads.
    #[derive(Debug)]
    struct AnyFrame;

    impl Task for AnyFrame {
        fn dim(&self) -> usize {
            3
        }
        fn compute(&mut self, _: &TaskContext, e: &mut [f64], j: &mut DMatrixViewMut<f64>) {
            e.fill(0.0);
            j.fill(0.0);
        }
    }

    /// Reads the frames it lists.
    #[derive(Debug)]
    struct Listing(Vec<FrameId>);

    impl Task for Listing {
        fn dim(&self) -> usize {
            3
        }
        fn frames(&self) -> Option<&[FrameId]> {
            Some(&self.0)
        }
        fn compute(&mut self, _: &TaskContext, e: &mut [f64], j: &mut DMatrixViewMut<f64>) {
            e.fill(0.0);
            j.fill(0.0);
        }
    }

    #[test]
    fn a_record_past_its_room_never_matches() {
        let mut c = hoap3();
        let room = c.placed.read.capacity();
        let mut listed = 0;
        c.stack.frames_read(|_| listed += 1);
        // One frame past the room, then exactly the room, the same first
        // entries: a partial record, which must not pass for the whole.
        let hand = c.model.frame("R_HAND").expect("frame");
        let h = c
            .insert_task(3, "many", Listing(vec![hand; room - listed + 1]), 0.01)
            .expect("inserted");
        let with_hand = left_out(&mut c);
        assert!(!with_hand.iter().any(|n| n == "R_HAND"), "{with_hand:?}");
        // With a task that may read any frame (neither record says them
        // all), every link is placed.
        c.task_mut(h).expect("task").0.pop();
        let any = c.insert_task(3, "any", AnyFrame, 0.01).expect("inserted");
        assert_eq!(left_out(&mut c), Vec::<String>::new());
        // Exactly the room, recorded whole: handed out unchanged, it matches.
        assert!(c.stack_mut().remove(any.id()));
        assert_eq!(left_out(&mut c), with_hand);
        c.task_mut(h).expect("task");
        assert_eq!(left_out(&mut c), with_hand);
    }

    #[test]
    fn a_task_that_may_read_any_frame_places_them_all() {
        let mut c = hoap3();
        c.insert_task(3, "any", AnyFrame, 0.01).expect("inserted");
        assert_eq!(left_out(&mut c), Vec::<String>::new());
    }

    #[test]
    fn a_frame_changed_through_task_mut_is_placed() {
        let mut c = hoap3();
        let tip = c.model.frame("R_HAND_TIP").expect("frame");
        let h = c
            .insert_task(3, "hand", hand_task(&c, tip), 0.01)
            .expect("inserted");
        let eye = c.model.frame("LEYE").expect("frame");
        assert!(left_out(&mut c).iter().any(|n| n == "LEYE"));
        c.task_mut(h).expect("task").frame = eye;
        let out = left_out(&mut c);
        assert!(!out.iter().any(|n| n == "LEYE"), "{out:?}");
    }

    #[test]
    fn a_task_handed_out_unchanged_keeps_the_marks_and_a_change_back_is_seen() {
        let mut c = hoap3();
        let tip = c.model.frame("R_HAND_TIP").expect("frame");
        let eye = c.model.frame("LEYE").expect("frame");
        let h = c
            .insert_task(3, "hand", hand_task(&c, tip), 0.01)
            .expect("inserted");
        let with_tip = left_out(&mut c);
        for _ in 0..3 {
            c.task_mut(h).expect("task");
            assert_eq!(left_out(&mut c), with_tip);
        }
        c.task_mut(h).expect("task").frame = eye;
        let with_eye = left_out(&mut c);
        assert!(with_eye.iter().any(|n| n == "R_HAND_TIP"), "{with_eye:?}");
        assert!(!with_eye.iter().any(|n| n == "LEYE"), "{with_eye:?}");
        c.task_mut(h).expect("task").frame = tip;
        assert_eq!(left_out(&mut c), with_tip);
        // A task that may read any frame, handed out again: still every frame.
        let any = c.insert_task(3, "any", AnyFrame, 0.01).expect("inserted");
        assert_eq!(left_out(&mut c), Vec::<String>::new());
        c.task_mut(any).expect("task");
        assert_eq!(left_out(&mut c), Vec::<String>::new());
        assert!(c.stack_mut().remove(any.id()));
        assert_eq!(left_out(&mut c), with_tip);
    }

    #[test]
    fn a_frame_the_model_lacks_is_refused_by_name_not_indexed() {
        let mut c = hoap3();
        let n = c.model.nframes();
        let q: Vec<f64> = vec![0.0; c.model.nq()];
        // Inserted: refused at once, naming the task.
        let err = c
            .insert_task(3, "stray", hand_task(&c, FrameId(n)), 0.01)
            .expect_err("an unknown frame");
        assert!(err.to_string().contains("stray"), "{err}");
        assert!(err.to_string().contains(&format!("frame {n}")), "{err}");
        // Changed through task_mut: the step refuses it, and steps again once
        // the frame is one of the model's.
        let tip = c.model.frame("R_HAND_TIP").expect("frame");
        let h = c
            .insert_task(3, "hand", hand_task(&c, tip), 0.01)
            .expect("inserted");
        c.step(&q, &[20.0; 8], 0.0).expect("step");
        for k in 1..3 {
            c.task_mut(h).expect("task").frame = FrameId(n + 7);
            match c.step(&q, &[20.0; 8], k as f64 * 1e-3) {
                Err(crate::controller::StepError::UnknownFrame {
                    task,
                    frame,
                    frames,
                }) => {
                    assert_eq!((task.as_str(), frame, frames), ("hand", n + 7, n));
                }
                other => panic!("{other:?}"),
            }
        }
        c.task_mut(h).expect("task").frame = tip;
        c.step(&q, &[20.0; 8], 3e-3).expect("step");
        assert!(!left_out(&mut c).iter().any(|f| f == "R_HAND_TIP"));
    }

    #[test]
    fn a_stack_of_a_larger_model_swapped_in_is_refused() {
        let big = crate::synthetic::build(crate::synthetic::Family::Humanoid, 100).expect("model");
        let big = Model::from_urdf_str(&big.urdf).expect("model");
        let cfg = crate::synthetic::humanoid_config().expect("config");
        let mut b = Controller::new(big.clone(), cfg).expect("controller");
        let far = FrameId(big.nframes() - 1);
        let task = FrameTask::new(
            far,
            FrameTaskKind::Position,
            nalgebra::Isometry3::identity(),
            big.nq(),
        );
        b.insert_task(3, "far", task, 0.01).expect("inserted");
        let mut a = hoap3();
        let q = vec![0.0; a.model.nq()];
        std::mem::swap(a.stack_mut(), b.stack_mut());
        let err = a
            .step(&q, &[20.0; 8], 0.0)
            .expect_err("another model's stack");
        assert!(
            matches!(
                &err,
                crate::controller::StepError::StackOfAnotherModel { stack_model, model, .. }
                    if stack_model == &big.name && model == &a.model.name
            ),
            "{err}"
        );
        // The smaller HOAP-3's stack in the humanoid's controller: its frames
        // all exist there, its joints are another tree's. Refused too.
        let qb = vec![0.0; big.nq()];
        assert!(matches!(
            b.step(&qb, &[20.0; 8], 0.0),
            Err(crate::controller::StepError::StackOfAnotherModel { .. })
        ));
        // Each swapped back, both step again.
        std::mem::swap(a.stack_mut(), b.stack_mut());
        a.step(&q, &[20.0; 8], 1e-3).expect("HOAP-3 steps");
        b.step(&qb, &[20.0; 8], 1e-3).expect("the humanoid steps");
    }

    #[test]
    fn a_stack_of_the_same_urdf_with_other_frames_is_refused_and_the_error_says_why() {
        let (model, cfg) = crate::testing::hoap3();
        let mut extended = model.clone();
        let parent = model.frame("R_FOOT").expect("frame");
        extended
            .add_frame("toe", parent, nalgebra::Isometry3::identity())
            .expect("added");
        let mut a = Controller::new(extended.clone(), cfg.clone()).expect("controller");
        let mut b = Controller::new(model.clone(), cfg).expect("controller");
        std::mem::swap(a.stack_mut(), b.stack_mut());
        let q = vec![0.0; model.nq()];
        let text = a
            .step(&q, &[20.0; 8], 0.0)
            .expect_err("refused")
            .to_string();
        let (n, m) = (model.nframes(), extended.nframes());
        assert!(text.contains(&format!("{n} frames")), "{text}");
        assert!(text.contains(&format!("{m} frames")), "{text}");
        assert!(text.contains("Controller::model"), "{text}");
        // The other way round too; a stack of another load of the same URDF
        // is accepted.
        assert!(b.step(&q, &[20.0; 8], 0.0).is_err());
        let mut c = hoap3();
        std::mem::swap(b.stack_mut(), c.stack_mut());
        b.step(&q, &[20.0; 8], 0.0).expect("the same tree");
    }

    /// Records the placement of its frame that the step hands it.
    #[derive(Debug)]
    struct Recorder {
        frame: FrameId,
        seen: Option<nalgebra::IsometryMatrix3<f64>>,
    }

    impl Task for Recorder {
        fn dim(&self) -> usize {
            3
        }
        fn frames(&self) -> Option<&[FrameId]> {
            Some(std::slice::from_ref(&self.frame))
        }
        fn compute(&mut self, ctx: &TaskContext, e: &mut [f64], j: &mut DMatrixViewMut<f64>) {
            self.seen = Some(crate::kinematics::frame_transform(
                ctx.data, self.frame, None,
            ));
            e.fill(0.0);
            j.fill(0.0);
        }
    }

    /// Inserts a recorder of `frame` as a new last operational level.
    fn insert_recorder(c: &mut Controller, frame: FrameId) -> crate::TaskHandle<Recorder> {
        let rec = Recorder { frame, seen: None };
        c.insert_task(3, "rec", rec, 0.01).expect("inserted")
    }

    /// `frame`'s placement by the full forward kinematics at `q`.
    fn placed_at(model: &Model, q: &[f64], frame: FrameId) -> nalgebra::IsometryMatrix3<f64> {
        let mut full = crate::Data::new(model);
        crate::kinematics::forward_kinematics(model, &mut full, q).expect("fk");
        crate::kinematics::frame_transform(&full, frame, None)
    }

    #[test]
    fn a_task_reads_its_frame_placed_at_this_step() {
        let mut c = hoap3();
        let model = c.model.clone();
        let eye = model.frame("LEYE").expect("frame");
        let tip = model.frame("R_HAND_TIP").expect("frame");
        let h = insert_recorder(&mut c, eye);
        let mut q: Vec<f64> = (0..model.nq()).map(|i| 0.01 * i as f64).collect();
        for (k, frame) in [(0, eye), (1, tip), (2, tip)] {
            if k == 1 {
                // Never placed before this step: a stale placement would be the identity.
                c.task_mut(h).expect("task").frame = frame;
            }
            q.iter_mut().for_each(|x| *x += 0.02);
            c.step(&q, &[20.0; 8], k as f64 * 1e-3).expect("step");
            let seen = c.stack().task(h).and_then(|t| t.seen).expect("computed");
            assert_eq!(seen, placed_at(&model, &q, frame), "step {k}");
        }
    }

    #[test]
    fn a_stack_swapped_for_another_is_marked_again() {
        // Each stack has had one task inserted: the same number of changes,
        // different frames (the foot's, always placed; an eye's, never).
        let (mut a, mut b) = (hoap3(), hoap3());
        let model = a.model.clone();
        let foot = model.frame("R_FOOT").expect("frame");
        let eye = model.frame("LEYE").expect("frame");
        insert_recorder(&mut a, foot);
        let h = insert_recorder(&mut b, eye);
        let q: Vec<f64> = (0..model.nq()).map(|i| 0.01 * i as f64).collect();
        a.step(&q, &[20.0; 8], 0.0).expect("step");
        std::mem::swap(a.stack_mut(), b.stack_mut());
        a.step(&q, &[20.0; 8], 1e-3).expect("step");
        let seen = a.stack().task(h).and_then(|t| t.seen).expect("computed");
        assert_eq!(seen, placed_at(&model, &q, eye));
    }
}
