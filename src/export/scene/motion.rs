//! The robot of a scene and its motion: the DH chain as joint and link nodes with the collision
//! capsules as geometry, the positioner as nodes the object hangs on, and one glTF animation keyed
//! from the sampled motion (`motion.csv`) at its `time_s`, so a viewer replays what was measured.
//! Between two keys the motion is linear in joint space, and a LINEAR rotation channel about one
//! fixed axis is linear in the angle as long as a step turns less than 180° (slerp takes the short
//! way), so longer moves get extra keys. Each axis has its own channel and times, thinned on its
//! own: a joint that hardly moves in a move needs few keys where the others accelerate.

use gltf_json::mesh::Mode;
use gltf_json::{Animation, Index, Node};
use nalgebra::{Point3, UnitQuaternion, Vector3};

use super::glb::{node, GlbWriter, Part};
use super::shapes::capsule;
use super::{colours, quaternion, to_f32, ObjectScene, SceneMotion, NEEDLE_DRAWN_RADIUS};
use crate::robot::cell::{tilt_axis, Positioner};
use crate::robot::dh::JOINTS;
use crate::robot::track::MotionSample;

/// Largest turn of any axis between two animation keys, radians.
const MAX_KEY_STEP: f64 = std::f64::consts::FRAC_PI_2;

/// Half length of the drawn positioner axes, metres.
const TABLE_AXIS_HALF: f64 = 0.12;

/// One animation key: seconds, the six arm joints and the positioner's two angles (radians).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct Key {
    pub(super) time: f64,
    pub(super) angles: [f64; JOINTS + 2],
}

/// Largest difference, radians, between an axis and the straight interpolation of the keys kept
/// around it, for a key inside a move to be left out of the animation: 1e-5 rad on each joint puts
/// the needle tip within about 0.03 mm of the sampled motion (arms under 1 m), well under a pixel.
const KEY_TOLERANCE: f64 = 1e-5;

/// Most keys one kept pair of keys may stand for (bounds the cost of thinning).
const MAX_THINNED_RUN: usize = 512;

/// Every animation key of the sampled motion, and whether each ends or starts a move.
pub(super) struct MotionKeys {
    keys: Vec<Key>,
    ends: Vec<bool>,
}

/// The animation keys of the sampled motion: its samples, with extra keys so that no axis turns
/// more than [`MAX_KEY_STEP`] between two, and times strictly increasing in `f32` as glTF asks (a
/// sample at the time of the one before adds no key). [`MotionKeys::channel`] thins them per axis.
pub(super) fn motion_keys(samples: &[MotionSample]) -> MotionKeys {
    let mut keys: Vec<Key> = Vec::new();
    // Whether each key ends or starts a move, and must stay.
    let mut ends: Vec<bool> = Vec::new();
    for (i, sample) in samples.iter().enumerate() {
        let move_end = i + 1 == samples.len()
            || i == 0
            || samples[i - 1].segment != sample.segment
            || samples[i + 1].segment != sample.segment;
        let next = Key { time: sample.time_s, angles: sample.pose.axes() };
        let Some(last) = keys.last().copied() else {
            keys.push(next);
            ends.push(true);
            continue;
        };
        let turn = (0..JOINTS + 2).map(|j| (next.angles[j] - last.angles[j]).abs()).fold(0.0, f64::max);
        let steps = (turn / MAX_KEY_STEP).ceil().max(1.0) as usize;
        for s in 1..=steps {
            let f = s as f64 / steps as f64;
            let key = Key {
                time: last.time + (next.time - last.time) * f,
                angles: std::array::from_fn(|j| last.angles[j] + (next.angles[j] - last.angles[j]) * f),
            };
            if key.time as f32 > keys[keys.len() - 1].time as f32 {
                keys.push(key);
                ends.push(move_end && s == steps);
            } else if move_end && s == steps {
                // The sample at the time of the key before stands for it.
                *ends.last_mut().expect("a key before") = true;
            }
        }
    }
    MotionKeys { keys, ends }
}

impl MotionKeys {
    /// The first key, the pose the scene starts in.
    pub(super) fn first(&self) -> Option<&Key> {
        self.keys.first()
    }

    /// The keys of `axis`'s channel: inside a move, keys that the straight interpolation of
    /// their neighbours reproduces within [`KEY_TOLERANCE`] on this axis are left out (moves are
    /// sampled finely, and where an axis cruises or hardly moves most samples lie on such lines);
    /// the ends of every move stay, so every waypoint of `joints.csv` has its key on every axis.
    pub(super) fn channel(&self, axis: usize) -> Vec<Key> {
        thin(&self.keys, &self.ends, axis)
    }
}

/// `keys` without those inside a run that the straight interpolation between the run's ends
/// reproduces within [`KEY_TOLERANCE`] on `axis`; keys marked in `keep` stay, and no two kept keys
/// are further apart than [`MAX_KEY_STEP`] on it.
fn thin(keys: &[Key], keep: &[bool], axis: usize) -> Vec<Key> {
    let Some(&first) = keys.first() else { return Vec::new() };
    let mut kept = vec![first];
    let mut start = 0;
    while start + 1 < keys.len() {
        let mut end = start + 1;
        while end + 1 < keys.len()
            && !keep[end]
            && end - start < MAX_THINNED_RUN
            && straight(&keys[start..=end + 1], axis)
        {
            end += 1;
        }
        kept.push(keys[end]);
        start = end;
    }
    kept
}

/// Whether every key of `run` lies within [`KEY_TOLERANCE`] on `axis` of the straight
/// interpolation between its first and last, which turn it no more than [`MAX_KEY_STEP`] apart.
fn straight(run: &[Key], axis: usize) -> bool {
    let (a, b) = (run[0], run[run.len() - 1]);
    let span = b.time - a.time;
    let (from, to) = (a.angles[axis], b.angles[axis]);
    (to - from).abs() <= MAX_KEY_STEP
        && run[1..run.len() - 1].iter().all(|k| {
            let f = if span > 0.0 { (k.time - a.time) / span } else { 0.0 };
            (k.angles[axis] - (from + (to - from) * f)).abs() <= KEY_TOLERANCE
        })
}

fn rz(angle: f64) -> [f32; 4] {
    quaternion(&UnitQuaternion::from_axis_angle(&Vector3::z_axis(), angle))
}

/// Adds the arm under `frame`, hangs `object` on the positioner (or straight under `frame`), and
/// adds the animation.
pub(super) fn add_robot_and_animation(
    gltf: &mut GlbWriter,
    frame: Index<Node>,
    object: Index<Node>,
    motion: &SceneMotion,
    scene: &ObjectScene,
) -> anyhow::Result<()> {
    let robot = motion.robot;
    let keys = motion_keys(&motion.tracking.samples);
    let start = keys.first().map_or_else(
        || {
            let mut angles = [0.0; JOINTS + 2];
            angles[..JOINTS].copy_from_slice(&robot.home);
            angles
        },
        |k| k.angles,
    );
    let links = gltf.material("robot_links", colours::LINKS);
    let add_capsules = |gltf: &mut GlbWriter, parent: Index<Node>, frame_index: usize| {
        for c in robot.capsules.iter().filter(|c| c.frame == frame_index) {
            let (points, indices) = capsule(&c.a, &c.b, c.radius);
            let points: Vec<[f32; 3]> = points.iter().map(to_f32).collect();
            let positions = gltf.positions(&points);
            let part = Part {
                positions,
                indices: Some(gltf.indices(&indices)),
                material: links,
                mode: Mode::Triangles,
            };
            let mesh = gltf.mesh(c.name, vec![part]);
            let link = gltf.node(node(c.name, Some(mesh), None, None));
            gltf.adopt(parent, link);
        }
    };

    let base = gltf.node(node(&robot.id, None, None, None));
    gltf.adopt(frame, base);
    add_capsules(gltf, base, 0);
    let mut parent = base;
    let mut joint_nodes = Vec::with_capacity(JOINTS);
    for (j, dh) in robot.chain.joints.iter().enumerate() {
        let joint = gltf.node(node(&format!("joint_{}", j + 1), None, None, Some(rz(start[j] + dh.offset))));
        gltf.adopt(parent, joint);
        let twist = quaternion(&UnitQuaternion::from_axis_angle(&Vector3::x_axis(), dh.alpha));
        let link = gltf.node(node(
            &format!("link_{}", j + 1),
            None,
            Some([dh.a as f32, 0.0, dh.d as f32]),
            Some(twist),
        ));
        gltf.adopt(joint, link);
        add_capsules(gltf, link, j + 1);
        joint_nodes.push(joint);
        parent = link;
    }
    let (points, indices) = capsule(&robot.tool.base(), &robot.tool.tip(), NEEDLE_DRAWN_RADIUS);
    let points: Vec<[f32; 3]> = points.iter().map(to_f32).collect();
    let positions = gltf.positions(&points);
    let material = gltf.material("needle", colours::NEEDLE);
    let part = Part { positions, indices: Some(gltf.indices(&indices)), material, mode: Mode::Triangles };
    let mesh = gltf.mesh("needle", vec![part]);
    let needle = gltf.node(node("needle", Some(mesh), None, None));
    gltf.adopt(parent, needle);

    // The positioner turns the object about its centre c: T(c)·Rz(q7)·T(−c) on a turntable,
    // T(c)·R_tilt(q7)·Rz(q8)·T(−c) on a tilt-and-turn positioner (the object's nodes are in the
    // robot frame with the positioner at zero).
    let axes = motion.positioner.map(|(positioner, centre)| {
        let (first, second) = match positioner {
            Positioner::TiltTurn { .. } => {
                let tilt = tilt_axis(&centre);
                let rotation = UnitQuaternion::from_axis_angle(&tilt, start[JOINTS]);
                let tilt_node = gltf.node(node(
                    "positioner_tilt",
                    None,
                    Some(to_f32(&centre)),
                    Some(quaternion(&rotation)),
                ));
                let turn_node = gltf.node(node("positioner_turn", None, None, Some(rz(start[JOINTS + 1]))));
                gltf.adopt(tilt_node, turn_node);
                ((tilt_node, tilt), Some(turn_node))
            }
            _ => {
                let table =
                    gltf.node(node("turntable", None, Some(to_f32(&centre)), Some(rz(start[JOINTS]))));
                ((table, Vector3::z_axis()), None)
            }
        };
        let carrier = second.unwrap_or(first.0);
        let on = gltf.node(node("on_positioner", None, Some(to_f32(&Point3::from(-centre.coords))), None));
        gltf.adopt(frame, first.0);
        gltf.adopt(carrier, on);
        gltf.adopt(on, object);
        let axis = gltf.positions(&[[0.0, 0.0, -TABLE_AXIS_HALF as f32], [0.0, 0.0, TABLE_AXIS_HALF as f32]]);
        let material = gltf.material("positioner_axis", colours::INSIDE_LOOPS);
        let mesh = gltf.mesh(
            "positioner_axis",
            vec![Part { positions: axis, indices: None, material, mode: Mode::Lines }],
        );
        let axis_node = gltf.node(node("positioner_axis", Some(mesh), None, None));
        gltf.adopt(carrier, axis_node);
        (first, second)
    });
    if axes.is_none() {
        gltf.adopt(frame, object);
    }

    if keys.keys.len() >= 2 {
        let mut animation = Animation {
            name: Some(format!("{} motion", scene.object)),
            channels: Vec::new(),
            samplers: Vec::new(),
            extensions: None,
            extras: Default::default(),
        };
        // One channel per axis, each with its keys and their times.
        let mut channel =
            |gltf: &mut GlbWriter, node: Index<Node>, axis: usize, turn: &dyn Fn(f64) -> [f32; 4]| {
                let kept = keys.channel(axis);
                let times = gltf.times(&kept.iter().map(|k| k.time as f32).collect::<Vec<_>>());
                let rotations: Vec<[f32; 4]> = kept.iter().map(|k| turn(k.angles[axis])).collect();
                gltf.rotation_channel(&mut animation, node, times, &rotations);
            };
        for (j, (joint, dh)) in joint_nodes.iter().zip(&robot.chain.joints).enumerate() {
            channel(gltf, *joint, j, &|angle| rz(angle + dh.offset));
        }
        if let Some(((first, axis), second)) = axes {
            channel(gltf, first, JOINTS, &|angle| quaternion(&UnitQuaternion::from_axis_angle(&axis, angle)));
            if let Some(turn) = second {
                channel(gltf, turn, JOINTS + 1, &rz);
            }
        }
        gltf.animation(animation);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::robot::Pose;

    fn sample(time_s: f64, q1: f64, table: f64) -> MotionSample {
        MotionSample {
            time_s,
            kind: "transit",
            segment: 0,
            straight: false,
            pose: Pose { q: [q1, 0.0, 0.0, 0.0, 0.0, 0.0], positioner: [table, 0.0] },
            tip: nalgebra::Point3::origin(),
            axis: Vector3::z(),
        }
    }

    #[test]
    fn keys_inside_a_move_on_a_straight_line_are_left_out_and_the_ends_of_moves_stay() {
        // One move turning q1 steadily (100 samples), one bending it along a parabola, one more.
        let mut records: Vec<MotionSample> = Vec::new();
        for i in 0..=100 {
            records.push(MotionSample { segment: 1, ..sample(i as f64 * 0.01, i as f64 * 0.001, 0.0) });
        }
        for i in 1..=100 {
            let t = 1.0 + i as f64 * 0.01;
            let bent = 0.1 + 0.02 * (i as f64 / 100.0).powi(2);
            records.push(MotionSample { segment: 2, ..sample(t, bent, 0.0) });
        }
        records.push(MotionSample { segment: 3, ..sample(2.5, 0.4, 0.0) });
        let keys = motion_keys(&records).channel(0);
        // The table does not move: its channel is the ends of the moves.
        assert_eq!(motion_keys(&records).channel(JOINTS).len(), 5);
        let times: Vec<f64> = keys.iter().map(|k| k.time).collect();
        // The steady move is its two ends; the bent one keeps what the line cannot stand for.
        assert_eq!(&times[..2], [0.0, 1.0]);
        assert!(times.contains(&2.0) && times.contains(&2.5), "{times:?}");
        assert!(keys.len() > 4 && keys.len() < 60, "{} keys", keys.len());
        // Every sample is replayed within the tolerance by the kept keys.
        for r in &records {
            let k = keys.partition_point(|k| k.time <= r.time_s).clamp(1, keys.len() - 1);
            let (a, b) = (keys[k - 1], keys[k]);
            let f = (r.time_s - a.time) / (b.time - a.time);
            let replayed = a.angles[0] + (b.angles[0] - a.angles[0]) * f.clamp(0.0, 1.0);
            assert!((replayed - r.pose.q[0]).abs() <= KEY_TOLERANCE * 1.000_001, "at {} s", r.time_s);
        }
    }

    #[test]
    fn long_turns_get_extra_keys_and_times_strictly_increase() {
        let records =
            [sample(0.0, 0.0, 0.0), sample(1.0, 3.0, 0.0), sample(1.0, 3.0, 0.0), sample(2.0, 3.0, -2.0)];
        let keys = motion_keys(&records).keys;
        // 3 rad of q1 in two steps of 1.5, then 2 rad of the table in two steps of 1.
        let times: Vec<f64> = keys.iter().map(|k| k.time).collect();
        assert_eq!(times, [0.0, 0.5, 1.0, 1.5, 2.0]);
        // Each channel keeps the steps of its own turn and not the other's.
        let times_of = |axis| motion_keys(&records).channel(axis).iter().map(|k| k.time).collect::<Vec<_>>();
        assert_eq!(times_of(0), [0.0, 0.5, 1.0, 2.0]);
        assert_eq!(times_of(JOINTS), [0.0, 1.0, 1.5, 2.0]);
        assert_eq!(keys[1].angles[0], 1.5);
        assert_eq!(keys[3].angles[JOINTS], -1.0);
        for pair in keys.windows(2) {
            let turn =
                (0..JOINTS + 2).map(|j| (pair[1].angles[j] - pair[0].angles[j]).abs()).fold(0.0, f64::max);
            assert!(turn <= MAX_KEY_STEP);
        }
    }
}
