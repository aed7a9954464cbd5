//! The programme: one pose per target of each loop by dynamic programming, for the least motion
//! time, a reconnect (a gap of skipped targets, or a change of branch or positioner setting) costing its
//! travel plus a fixed cost; then the motion is built from the picks.

use nalgebra::Vector3;

use super::{Candidate, CutTarget, Plan, Planner, Pose, TimedPlan};
use crate::robot::dh::Joints;
use crate::robot::feasibility::Infeasible;
use crate::robot::timing::{JointProfile, AXES};

/// Least cost of a plan ending at a candidate, and the (target, candidate) it came from.
type Step = (f64, Option<(usize, usize)>);

impl Planner<'_> {
    /// The timing of the joint move between two poses: every axis of the arm and the positioner
    /// on one profile, within its speed and acceleration limits.
    pub(crate) fn joint_profile(&self, a: &Pose, b: &Pose) -> JointProfile {
        let (a, b) = (a.axes(), b.axes());
        let delta: [f64; AXES] = std::array::from_fn(|j| b[j] - a[j]);
        JointProfile::new(&delta, self.limits())
    }

    /// Duration of the joint move between two poses, seconds.
    pub(crate) fn move_time(&self, a: &Pose, b: &Pose) -> f64 {
        self.joint_profile(a, b).duration
    }

    /// Branch and angle per target of one loop by dynamic programming: least motion time, a
    /// reconnect (a gap of skipped targets, or a change of branch or angle) costing its travel
    /// plus [`PlanOptions::reconnect_cost`]. `candidates[i]` belongs to the loop's `i`-th target.
    pub(crate) fn choose(&self, candidates: &[Option<Vec<Candidate>>]) -> Vec<Option<Candidate>> {
        // best[i][k]: least cost of a plan ending at candidate k of target i, with its predecessor.
        let mut best: Vec<Vec<Step>> = Vec::with_capacity(candidates.len());
        let mut last: Option<usize> = None;
        for (i, cands) in candidates.iter().enumerate() {
            let Some(cands) = cands else {
                best.push(Vec::new());
                continue;
            };
            let row = cands
                .iter()
                .map(|c| {
                    let Some(p) = last else { return (0.0, None) };
                    let previous = candidates[p].as_ref().map_or(&[][..], Vec::as_slice);
                    previous
                        .iter()
                        .enumerate()
                        .map(|(k, pc)| {
                            let continuous = p + 1 == i && pc.branch == c.branch && pc.angle == c.angle;
                            let step = self.move_time(&pc.pose, &c.pose)
                                + if continuous { 0.0 } else { self.options.reconnect_cost };
                            (best[p][k].0 + step, Some((p, k)))
                        })
                        .fold((f64::INFINITY, None), |acc, x| if x.0 < acc.0 { x } else { acc })
                })
                .collect();
            best.push(row);
            last = Some(i);
        }
        let mut chosen = vec![None; candidates.len()];
        let Some(end) = last else { return chosen };
        let mut at = best[end]
            .iter()
            .enumerate()
            .fold((f64::INFINITY, 0), |acc, (k, x)| if x.0 < acc.0 { (x.0, k) } else { acc })
            .1;
        let mut i = end;
        loop {
            chosen[i] = candidates[i].as_ref().map(|c| c[at]);
            match best[i][at].1 {
                Some((p, k)) => (i, at) = (p, k),
                None => break,
            }
        }
        chosen
    }

    /// The motion time of `plan`, seconds: each straight move time-optimal along its path, each
    /// joint move on its profile (what the tracking reports as `cycle_time_s`).
    pub(crate) fn duration(&self, plan: &Plan) -> f64 {
        (1..plan.waypoints.len())
            .map(|k| match plan.line_to(k) {
                Some(line) => self.linear_times(line).last().copied().unwrap_or(0.0),
                None => self.move_time(&plan.waypoints[k - 1].pose, &plan.waypoints[k].pose),
            })
            .sum()
    }

    /// The plan by the closed form: candidates, dynamic programming per loop, execution.
    pub(crate) fn plan(&self, targets: &[CutTarget], home: &Joints, lift_normal: &Vector3<f64>) -> Plan {
        let found: Vec<Result<Vec<Candidate>, Infeasible>> =
            targets.iter().map(|t| self.candidates(t)).collect();
        let mut chosen: Vec<Result<Vec<Candidate>, Infeasible>> = Vec::with_capacity(targets.len());
        let mut start = 0;
        while start < targets.len() {
            let id = targets[start].loop_id;
            let end = (start..targets.len()).find(|&k| targets[k].loop_id != id).unwrap_or(targets.len());
            let per_target: Vec<Option<Vec<Candidate>>> =
                found[start..end].iter().map(|f| f.as_ref().ok().cloned()).collect();
            let picks = self.choose(&per_target);
            for (k, pick) in picks.into_iter().enumerate() {
                chosen.push(match (&found[start + k], pick) {
                    (Err(reason), _) => Err(*reason),
                    // The programme's pick first, then the others nearest to it, as fallbacks.
                    (Ok(all), Some(c)) => {
                        let mut order = all.clone();
                        order.sort_by(|a, b| {
                            let key = |x: &Candidate| (x != &c, self.move_time(&c.pose, &x.pose));
                            let (ka, kb) = (key(a), key(b));
                            ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
                        });
                        Ok(order)
                    }
                    (Ok(all), None) => Ok(all.clone()),
                });
            }
            start = end;
        }
        self.execute(targets, &chosen, home, lift_normal)
    }

    /// [`Planner::plan`], timed.
    pub(crate) fn timed_plan(
        &self,
        targets: &[CutTarget],
        home: &Joints,
        lift_normal: &Vector3<f64>,
    ) -> TimedPlan {
        let started = std::time::Instant::now();
        let plan = self.plan(targets, home, lift_normal);
        TimedPlan { plan, ms: started.elapsed().as_secs_f64() * 1e3 }
    }
}
