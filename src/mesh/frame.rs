//! The unit frame. Welding, repair, the plane search and the cut all multiply coordinates
//! (areas, volumes, the inertia's fifth powers), so a file in units far from the object's size
//! overflows or underflows f64 long before its coordinates do: a cube 1e120 across has an infinite
//! volume, one 1e-60 across a section too small to triangulate. So the pipeline works on the
//! object moved to its box centre and scaled to between 1 and 2 across, and maps what it found
//! back to the file's units at the end. The scale is a power of two, so scaling is exact both ways
//! (only the centring rounds), and results do not depend on the file's units.
//!
//! A file whose coordinates already lie in a comfortable range (every |coordinate| ≤ 2^20 and the
//! box at least 2^-20 across) keeps them: its frame is the identity, and the vertices of its halves
//! are the file's own bits.

use nalgebra::{Point3, Vector3};

use super::{Mesh, MeshError, PreparedMesh};

/// Largest |coordinate| a file keeps as it is (2^20).
const COMFORTABLE_COORDINATE: f64 = 1_048_576.0;
/// Smallest box size (its largest side) a file keeps as it is (2^-20).
const COMFORTABLE_SIZE: f64 = 1.0 / 1_048_576.0;

/// File coordinates `x` and unit coordinates `u`: `x = scale · u + centre`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Frame {
    centre: Vector3<f64>,
    /// A power of two.
    scale: f64,
}

impl Frame {
    /// The file's own coordinates.
    pub const IDENTITY: Self = Self { centre: Vector3::new(0.0, 0.0, 0.0), scale: 1.0 };

    /// The frame for a mesh with these positions (all finite): the identity when they are
    /// comfortable, else the box centre and the power of two at or below the box's largest side.
    /// An error when the box is wider than f64 can hold, or so small that its size is denormal.
    pub fn of(positions: &[Point3<f64>]) -> Result<Self, MeshError> {
        let (lo, hi) = super::volume::bounding_box(positions);
        let size = (hi - lo).max();
        let largest = lo.coords.abs().max().max(hi.coords.abs().max());
        if !size.is_finite() {
            return Err(MeshError::OutOfRange {
                reason: format!(
                    "the coordinates run from {:e} to {:e}, a span wider than f64 can hold",
                    lo.coords.min(),
                    hi.coords.max()
                ),
            });
        }
        if size == 0.0 || (largest <= COMFORTABLE_COORDINATE && size >= COMFORTABLE_SIZE) {
            // A box of no size is left to the checks that say what is wrong with it.
            return Ok(Self::IDENTITY);
        }
        if size < f64::MIN_POSITIVE {
            return Err(MeshError::OutOfRange {
                reason: format!(
                    "the object is {size:e} across, below the smallest normal f64 ({:e})",
                    f64::MIN_POSITIVE
                ),
            });
        }
        // Halves first: their sum cannot overflow.
        let centre = lo.coords * 0.5 + hi.coords * 0.5;
        Ok(Self { centre, scale: 2f64.powi(size.log2().floor() as i32) })
    }

    /// True when the frame leaves coordinates as they are.
    pub fn is_identity(&self) -> bool {
        *self == Self::IDENTITY
    }

    /// A file point in unit coordinates.
    pub fn to_unit(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from((p.coords - self.centre) / self.scale)
    }

    /// A unit point in file coordinates.
    pub fn to_file(&self, p: &Point3<f64>) -> Point3<f64> {
        Point3::from(p.coords * self.scale + self.centre)
    }

    /// A length (or a plane offset's change) in file units.
    pub fn length(&self, l: f64) -> f64 {
        l * self.scale
    }

    /// An area in file units.
    pub fn area(&self, a: f64) -> f64 {
        a * self.scale * self.scale
    }

    /// A volume in file units.
    pub fn volume(&self, v: f64) -> f64 {
        v * self.scale * self.scale * self.scale
    }

    /// A volume in file units, or an error when f64 cannot hold it (the object's size cubed
    /// overflows, or underflows to a denormal).
    pub fn checked_volume(&self, v: f64) -> Result<f64, MeshError> {
        let file = self.volume(v);
        if v == 0.0 || (file.is_finite() && file.abs() >= f64::MIN_POSITIVE) {
            return Ok(file);
        }
        let decades = v.abs().log10() + 3.0 * self.scale.log10();
        Err(MeshError::OutOfRange {
            reason: format!(
                "the enclosed volume is about 1e{decades:.0} in the file's units, outside the range of f64 \
                 (about 1e-308 to 1e308)"
            ),
        })
    }

    /// Moves every position of `mesh` into unit coordinates.
    pub fn mesh_to_unit(&self, mesh: &mut Mesh) {
        if !self.is_identity() {
            mesh.positions.iter_mut().for_each(|p| *p = self.to_unit(p));
        }
    }

    /// Moves every position of `mesh` back into file coordinates.
    pub fn mesh_to_file(&self, mesh: &mut Mesh) {
        if !self.is_identity() {
            mesh.positions.iter_mut().for_each(|p| *p = self.to_file(p));
        }
    }
}

impl PreparedMesh {
    /// The prepared mesh of unit coordinates in file units. The inertia (scaled by the fifth
    /// power of the scale) may overflow for objects over about 1e61 across; only the plane search
    /// reads it, before this.
    pub fn to_file(&mut self, frame: &Frame) -> Result<(), MeshError> {
        if frame.is_identity() {
            return Ok(());
        }
        frame.mesh_to_file(&mut self.mesh);
        self.mass.volume = frame.checked_volume(self.mass.volume)?;
        self.mass.centroid = frame.to_file(&self.mass.centroid);
        self.mass.inertia *= frame.scale.powi(5);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn frame_of(points: &[[f64; 3]]) -> Result<Frame, MeshError> {
        Frame::of(&points.iter().map(|&[x, y, z]| Point3::new(x, y, z)).collect::<Vec<_>>())
    }

    #[test]
    fn comfortable_coordinates_keep_the_identity() {
        assert!(frame_of(&[[0.0; 3], [1.0, 2.0, 3.0]]).unwrap().is_identity());
        assert!(frame_of(&[[-1e6, 0.0, 0.0], [1e6, 1e-5, 0.0]]).unwrap().is_identity());
        // A box of no size is left to the later checks.
        assert!(frame_of(&[[5.0; 3], [5.0; 3]]).unwrap().is_identity());
    }

    #[test]
    fn other_scales_get_the_box_centre_and_a_power_of_two() {
        let f = frame_of(&[[1e100, 0.0, 0.0], [3e100, 1e100, 1e100]]).unwrap();
        assert_eq!(f.centre, Vector3::new(2e100, 0.5e100, 0.5e100));
        assert_eq!(f.scale.log2().fract(), 0.0);
        assert!((1.0..2.0).contains(&(2e100 / f.scale)), "{}", f.scale);
        // There and back: the scale is exact, only the centring rounds.
        let p = Point3::new(1.5e100, 0.25e100, 0.75e100);
        assert!((f.to_file(&f.to_unit(&p)) - p).norm() <= 1e-15 * 2e100);
        let tiny = frame_of(&[[0.0; 3], [1e-100, 1e-100, 1e-100]]).unwrap();
        assert_eq!(tiny.checked_volume(1.0).unwrap(), tiny.scale.powi(3));
    }

    #[test]
    fn what_f64_cannot_hold_is_a_clear_error() {
        let wide = frame_of(&[[-1e308, 0.0, 0.0], [1e308, 0.0, 0.0]]).unwrap_err();
        assert!(wide.to_string().contains("wider than f64 can hold"), "{wide}");
        let small = frame_of(&[[0.0; 3], [1e-310, 1e-310, 1e-310]]).unwrap_err();
        assert!(small.to_string().contains("below the smallest normal f64"), "{small}");
        let big = frame_of(&[[0.0; 3], [1e150, 1e150, 1e150]]).unwrap();
        let error = big.checked_volume(1.0).unwrap_err().to_string();
        assert!(error.contains("about 1e450 in the file's units"), "{error}");
        let little = frame_of(&[[0.0; 3], [1e-150, 1e-150, 1e-150]]).unwrap();
        assert!(little.checked_volume(1.0).is_err());
    }
}
