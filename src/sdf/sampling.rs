//! Ray directions in a cone: a golden-angle spiral, uniform in solid angle.
//!
//! Ray i of N makes the angle θ_i with the cone axis, cos θ_i = 1 − (1 − cos h)(i + ½)/N
//! (h the half-opening), so the N rays cut the spherical cap into N equal areas; its azimuth
//! is φ_i = i·γ + φ₀ with γ the golden angle and φ₀ hashed from the vertex index, so two
//! neighbouring vertices do not sample the same directions, and every run (on any number of
//! threads) samples the same ones.

use glam::Vec3;

/// The golden angle π(3 − √5), in radians.
const GOLDEN_ANGLE: f32 = 2.399_963_3;

/// Directions in the local frame of the cone (axis +z) and their angles to the axis.
#[derive(Debug, Clone)]
pub struct ConeSamples {
    /// (cos θ_i, sin θ_i, θ_i) of every ray.
    rings: Vec<(f32, f32, f32)>,
}

impl ConeSamples {
    /// The `n` rays of a cone of full opening `cone_angle_deg`.
    pub fn new(n: u32, cone_angle_deg: f32) -> Self {
        let cos_h = (cone_angle_deg.to_radians() * 0.5).cos();
        let rings = (0..n)
            .map(|i| {
                let c = 1.0 - (1.0 - cos_h) * (i as f32 + 0.5) / n as f32;
                let s = (1.0 - c * c).max(0.0).sqrt();
                (c, s, c.clamp(-1.0, 1.0).acos())
            })
            .collect();
        ConeSamples { rings }
    }

    /// Number of rays.
    pub fn len(&self) -> usize {
        self.rings.len()
    }

    /// `true` with no rays.
    pub fn is_empty(&self) -> bool {
        self.rings.is_empty()
    }

    /// Angle of ray `i` to the axis, in radians.
    pub fn theta(&self, i: usize) -> f32 {
        self.rings[i].2
    }

    /// World direction of ray `i` about the unit `axis`, spun by `phi0` radians.
    #[inline]
    pub fn direction(&self, i: usize, axis: Vec3, b1: Vec3, b2: Vec3, phi0: f32) -> Vec3 {
        let (c, s, _) = self.rings[i];
        let (sp, cp) = (i as f32 * GOLDEN_ANGLE + phi0).sin_cos();
        (axis * c + (b1 * cp + b2 * sp) * s).normalize()
    }
}

/// An orthonormal basis (b1, b2) completing the unit vector `n` (Duff et al. 2017,
/// "Building an orthonormal basis, revisited", JCGT 6(1)).
#[inline]
pub fn orthonormal_basis(n: Vec3) -> (Vec3, Vec3) {
    let sign = 1.0f32.copysign(n.z);
    let a = -1.0 / (sign + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + sign * n.x * n.x * a, sign * b, -sign * n.x), Vec3::new(b, sign + n.y * n.y * a, -n.y))
}

/// A rotation angle in [0, 2π) from the vertex index and a seed (SplitMix64 finaliser of
/// the two in one word; seed 0 is [`crate::sdf::SdfParams`]'s default).
#[inline]
pub fn hashed_angle(vertex: u32, seed: u32) -> f32 {
    let mut z = (u64::from(vertex) | (u64::from(seed) << 32)).wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    ((z >> 40) as f32 / (1u64 << 24) as f32) * std::f32::consts::TAU
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn directions_stay_in_the_cone_and_basis_is_orthonormal() {
        let s = ConeSamples::new(30, 120.0);
        for n in [Vec3::Z, -Vec3::Z, Vec3::new(0.3, -0.5, 0.8).normalize(), Vec3::X] {
            let (b1, b2) = orthonormal_basis(n);
            assert!(b1.dot(n).abs() < 1e-6 && b2.dot(n).abs() < 1e-6 && b1.dot(b2).abs() < 1e-6);
            for i in 0..s.len() {
                let d = s.direction(i, n, b1, b2, 1.234);
                assert!((d.length() - 1.0).abs() < 1e-5);
                assert!(d.dot(n) >= 0.5 - 1e-5, "ray {i} at {} deg", d.dot(n).acos().to_degrees());
            }
        }
        // Equal-area rings: the mean of cos θ over the cap is (1 + cos h) / 2.
        let mean: f32 = (0..s.len()).map(|i| s.theta(i).cos()).sum::<f32>() / s.len() as f32;
        assert!((mean - 0.75).abs() < 1e-5, "{mean}");
    }
}
