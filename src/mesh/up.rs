//! The up axis. cutsim works z-up: the robot stands on the xy plane, and the plane, the halves
//! and the placement are all taken in z-up coordinates. glTF is y-up by its specification; STL,
//! PLY, OFF and OBJ have no rule and are taken as z-up, as CAD tools and scanners write them.
//! A file whose up axis is not z is turned on reading by the quarter turn that takes its up axis
//! to +z: about x for y-up (`(x, y, z) → (x, −z, y)`, as Blender's glTF importer does), about y for
//! x-up (`(x, y, z) → (−z, y, x)`). The turns only swap and negate coordinates, so they are exact.

use serde::{Deserialize, Serialize};

use super::Mesh;

/// The axis of a file that points up.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// +x is up.
    X,
    /// +y is up (glTF).
    Y,
    /// +z is up (cutsim, the robot).
    Z,
}

impl Axis {
    /// Lower-case name, as on the command line and in the rows.
    pub fn as_str(self) -> &'static str {
        match self {
            Self::X => "x",
            Self::Y => "y",
            Self::Z => "z",
        }
    }

    /// Turns `mesh`, whose up axis is `self`, so that up is +z (a rotation: the triangles keep
    /// their orientation and the volume its sign).
    pub fn turn_to_z_up(self, mesh: &mut Mesh) {
        let turn = |p: &mut nalgebra::Point3<f64>| match self {
            Self::X => *p = nalgebra::Point3::new(-p.z, p.y, p.x),
            Self::Y => *p = nalgebra::Point3::new(p.x, -p.z, p.y),
            Self::Z => {}
        };
        mesh.positions.iter_mut().for_each(turn);
    }
}

impl std::fmt::Display for Axis {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

impl std::str::FromStr for Axis {
    type Err = String;

    fn from_str(s: &str) -> Result<Self, String> {
        [Self::X, Self::Y, Self::Z]
            .into_iter()
            .find(|a| a.as_str() == s)
            .ok_or_else(|| format!("unknown up axis '{s}'; use x, y or z"))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Point3;

    #[test]
    fn each_up_axis_is_turned_to_z_by_a_rotation() {
        let tip = |axis: Axis, p: [f64; 3]| {
            let mut mesh = Mesh::new(vec![Point3::from(p)], vec![]);
            axis.turn_to_z_up(&mut mesh);
            mesh.positions[0]
        };
        // The up axis goes to +z, and x and y keep a right-handed frame.
        assert_eq!(tip(Axis::Y, [0.0, 1.0, 0.0]), Point3::new(0.0, 0.0, 1.0));
        assert_eq!(tip(Axis::Y, [1.0, 0.0, 0.0]), Point3::new(1.0, 0.0, 0.0));
        assert_eq!(tip(Axis::Y, [0.0, 0.0, 1.0]), Point3::new(0.0, -1.0, 0.0));
        assert_eq!(tip(Axis::X, [1.0, 0.0, 0.0]), Point3::new(0.0, 0.0, 1.0));
        assert_eq!(tip(Axis::X, [0.0, 1.0, 0.0]), Point3::new(0.0, 1.0, 0.0));
        assert_eq!(tip(Axis::Z, [1.0, 2.0, 3.0]), Point3::new(1.0, 2.0, 3.0));
        let cube = crate::mesh::test_shapes::cube();
        for axis in [Axis::X, Axis::Y] {
            let mut turned = cube.clone();
            axis.turn_to_z_up(&mut turned);
            // A mirror would turn the cube inside out, and prepare would have to repair it.
            let prepared = crate::mesh::prepare(turned).expect("a solid");
            assert_eq!((prepared.mass.volume, prepared.repaired), (1.0, false), "{axis}");
        }
        assert_eq!("y".parse::<Axis>(), Ok(Axis::Y));
        assert!("up".parse::<Axis>().unwrap_err().contains("use x, y or z"));
    }
}
