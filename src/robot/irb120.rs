//! The ABB IRB 120 as a DH chain, with link capsules for collision checks.
//!
//! The table is the one of ROS-Industrial's `abb_irb120_support` URDF written as standard DH: at
//! all-zero joints the arm stands up with the forearm pointing forward and the flange at
//! (0.374, 0, 0.630) m. Capsules are segments fixed in one DH frame plus a radius; they enclose the
//! URDF collision meshes of the base, link 1, upper arm, forearm, wrist and flange.

use super::dh::{DhChain, DhJoint, JointRange, Joints};
use nalgebra::Point3;
use std::f64::consts::{FRAC_PI_2, PI};

const fn deg(d: f64) -> f64 {
    d * PI / 180.0
}

/// The IRB 120 table of docs/design.md, step 6 (ranges and speeds from the ABB product specification).
pub const IRB120: DhChain = DhChain {
    joints: [
        // 1 waist
        DhJoint {
            offset: 0.0,
            d: 0.290,
            a: 0.0,
            alpha: -FRAC_PI_2,
            range: JointRange::symmetric(deg(165.0)),
            speed: deg(250.0),
        },
        // 2 shoulder
        DhJoint {
            offset: -FRAC_PI_2,
            d: 0.0,
            a: 0.270,
            alpha: 0.0,
            range: JointRange::symmetric(deg(110.0)),
            speed: deg(250.0),
        },
        // 3 elbow
        DhJoint {
            offset: 0.0,
            d: 0.0,
            a: 0.070,
            alpha: -FRAC_PI_2,
            range: JointRange::new(deg(-110.0), deg(70.0)),
            speed: deg(250.0),
        },
        // 4 wrist roll
        DhJoint {
            offset: 0.0,
            d: 0.302,
            a: 0.0,
            alpha: FRAC_PI_2,
            range: JointRange::symmetric(deg(160.0)),
            speed: deg(320.0),
        },
        // 5 wrist bend
        DhJoint {
            offset: 0.0,
            d: 0.0,
            a: 0.0,
            alpha: -FRAC_PI_2,
            range: JointRange::symmetric(deg(120.0)),
            speed: deg(320.0),
        },
        // 6 flange turn
        DhJoint {
            offset: 0.0,
            d: 0.072,
            a: 0.0,
            alpha: 0.0,
            range: JointRange::symmetric(deg(400.0)),
            speed: deg(420.0),
        },
    ],
};

/// Distance from the wrist centre (where axes 4, 5, 6 meet: the origin of frames 4 and 5) to the
/// flange, metres.
pub(crate) const WRIST_TO_FLANGE: f64 = 0.072;

/// The shoulder axis' point above the waist, robot base frame, metres (d1 of the table).
pub(crate) const SHOULDER: Point3<f64> = Point3::new(0.0, 0.0, 0.290);

/// Largest distance from [`SHOULDER`] to the wrist centre, metres: the upper arm (a2) plus the
/// elbow-to-wrist offset √(a3² + d4²), about 0.58 m.
pub(crate) fn wrist_reach() -> f64 {
    let j = &IRB120.joints;
    j[1].a + j[2].a.hypot(j[3].d)
}

/// Largest distance from [`SHOULDER`] to the needle tip with a needle of `tool_length`, metres.
pub(crate) fn max_tip_reach(tool_length: f64) -> f64 {
    wrist_reach() + WRIST_TO_FLANGE + tool_length
}

/// Home pose: arm upright, forearm forward, wrist bent 90° so the needle points straight down from
/// the flange at (0.302, 0, 0.558) m. Away from the wrist singularity q5 = 0 and well inside every
/// range, so tracking starts with room to move every joint both ways.
pub(crate) const HOME: Joints = [0.0, 0.0, 0.0, 0.0, FRAC_PI_2, 0.0];

/// A link enclosed by a capsule: the segment `a → b`, both given in DH frame `frame`, swept by a
/// ball of `radius`. Joints `1..=frame` move it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinkCapsule {
    /// Link name in messages and tables (`upper_arm`).
    pub name: &'static str,
    /// DH frame that carries the segment.
    pub frame: usize,
    /// Segment start, in `frame`, metres.
    pub a: Point3<f64>,
    /// Segment end, in `frame`, metres.
    pub b: Point3<f64>,
    /// Ball radius, metres.
    pub radius: f64,
}

/// IRB 120 link capsules, the four arm links first (their indices are used elsewhere), then the
/// base and link 1. Frame 0 is the base (fixed), frame 1 sits on the shoulder axis, frame 2 on the elbow axis, frame 3
/// 0.070 m up the elbow housing (its z runs along the forearm), frame 4 at the wrist centre, frame 6
/// at the flange (z along the needle).
pub(crate) const IRB120_CAPSULES: [LinkCapsule; 6] = [
    // Upper arm: shoulder axis to elbow axis. In frame 2 the shoulder lies 0.270 m back along x.
    LinkCapsule {
        name: "upper_arm",
        frame: 2,
        a: Point3::new(-0.270, 0.0, 0.0),
        b: Point3::new(0.0, 0.0, 0.0),
        radius: 0.14,
    },
    // Forearm: from the top of the elbow housing along z3 to the wrist centre.
    LinkCapsule {
        name: "forearm",
        frame: 3,
        a: Point3::new(0.0, 0.0, 0.0),
        b: Point3::new(0.0, 0.0, 0.302),
        radius: 0.08,
    },
    // Wrist: wrist centre towards the flange, ending so its cap is flush with the flange plane.
    LinkCapsule {
        name: "wrist",
        frame: 6,
        a: Point3::new(0.0, 0.0, -WRIST_TO_FLANGE),
        b: Point3::new(0.0, 0.0, -0.055),
        radius: 0.055,
    },
    // Flange and needle holder.
    LinkCapsule {
        name: "flange",
        frame: 6,
        a: Point3::new(0.0, 0.0, -0.02),
        b: Point3::new(0.0, 0.0, 0.0),
        radius: 0.02,
    },
    // Base, fixed: the 180 mm square footprint and the housing of axis 1 up to 0.20 m, a cylinder
    // of r = 0.10 m on the waist axis (the half-width 0.09 m plus the cable connectors at the
    // back); the capsule's caps reach 0.10 m below the floor, where nothing else may be anyway.
    LinkCapsule {
        name: "base",
        frame: 0,
        a: Point3::new(0.0, 0.0, 0.0),
        b: Point3::new(0.0, 0.0, 0.20),
        radius: 0.10,
    },
    // Link 1, turned by the waist: from 0.20 m up the waist axis to the shoulder axis (in frame 1
    // the waist axis is −y, the base at z = 0.20 m is y = +0.09), r = 0.10 m like the base. The
    // shoulder housing around the axis is inside the upper-arm capsule (r = 0.14 m about it).
    LinkCapsule {
        name: "link1",
        frame: 1,
        a: Point3::new(0.0, 0.09, 0.0),
        b: Point3::new(0.0, 0.0, 0.0),
        radius: 0.10,
    },
];

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use nalgebra::Vector3;
    use rs_opw_kinematics::kinematic_traits::Kinematics;
    use rs_opw_kinematics::kinematics_impl::OPWKinematics;
    use rs_opw_kinematics::parameters::opw_kinematics::Parameters;

    fn joints_in_range(rng: &mut crate::rng::SplitMix64) -> Joints {
        std::array::from_fn(|i| rng.range(IRB120.joints[i].range.min, IRB120.joints[i].range.max))
    }

    #[test]
    fn zero_joints_put_the_flange_at_the_datasheet_point() {
        let f = IRB120.flange(&[0.0; 6]);
        assert_relative_eq!(f.translation.vector, Vector3::new(0.374, 0.0, 0.630), epsilon = 1e-12);
    }

    #[test]
    fn reach_follows_from_the_table() {
        assert_relative_eq!(wrist_reach(), 0.27 + 0.07f64.hypot(0.302), epsilon = 1e-15);
        assert!((wrist_reach() - 0.58).abs() < 0.001);
        assert_eq!(SHOULDER.z, IRB120.joints[0].d);
    }

    #[test]
    fn home_points_the_needle_down() {
        let frames = IRB120.forward(&HOME);
        assert_relative_eq!(frames.tool_axis(), -Vector3::z(), epsilon = 1e-12);
        assert_relative_eq!(
            frames.flange().translation.vector,
            Vector3::new(0.302, 0.0, 0.630 - 0.072),
            epsilon = 1e-12
        );
    }

    #[test]
    fn flange_positions_match_rs_opw_kinematics() {
        let opw = OPWKinematics::new(Parameters::irb120_3_58());
        let mut rng = crate::rng::SplitMix64::new(120);
        let mut worst: f64 = 0.0;
        for _ in 0..5000 {
            let q = joints_in_range(&mut rng);
            let ours = IRB120.flange(&q).translation.vector;
            // Joint angles map one to one: both tables use ROS-Industrial joint zeros and signs.
            let theirs = opw.forward(&q).translation;
            let diff = (ours - Vector3::new(theirs.x, theirs.y, theirs.z)).norm();
            worst = worst.max(diff);
        }
        assert!(worst < 1e-12, "worst flange position difference {worst:e} m");
    }

    #[test]
    fn capsules_follow_the_links_at_zero() {
        let frames = IRB120.forward(&[0.0; 6]);
        let ends: Vec<_> = IRB120_CAPSULES
            .iter()
            .map(|c| (frames.frames[c.frame] * c.a, frames.frames[c.frame] * c.b))
            .collect();
        assert_relative_eq!(ends[0].0, Point3::new(0.0, 0.0, 0.290), epsilon = 1e-12);
        assert_relative_eq!(ends[0].1, Point3::new(0.0, 0.0, 0.560), epsilon = 1e-12);
        assert_relative_eq!(ends[1].0, Point3::new(0.0, 0.0, 0.630), epsilon = 1e-12);
        assert_relative_eq!(ends[1].1, Point3::new(0.302, 0.0, 0.630), epsilon = 1e-12);
        assert_relative_eq!(ends[2].0, Point3::new(0.302, 0.0, 0.630), epsilon = 1e-12);
        assert_relative_eq!(ends[4].1, Point3::new(0.0, 0.0, 0.20), epsilon = 1e-12);
        // Link 1 runs down the waist axis whatever q1 is.
        for q1 in [-2.0, 0.0, 1.0] {
            let f = IRB120.forward(&[q1, 0.3, 0.0, 0.0, 0.0, 0.0]);
            assert_relative_eq!(
                f.frames[1] * IRB120_CAPSULES[5].a,
                Point3::new(0.0, 0.0, 0.20),
                epsilon = 1e-12
            );
        }
    }
}
