//! Angle conventions (DeepMIMO's): azimuth from +x counter-clockwise, zenith
//! from +z (90 degrees = horizon); spherical unit vectors for polarisation.

use crate::geometry::Vec3;

/// Azimuth and zenith of direction `d`, in degrees: azimuth in (-180, 180]
/// from +x counter-clockwise, zenith in [0, 180] from +z.
pub fn direction_angles_deg(d: Vec3) -> (f64, f64) {
    let n = d.norm();
    let az = d.y.atan2(d.x).to_degrees();
    let zen = (d.z / n).clamp(-1.0, 1.0).acos().to_degrees();
    (az, zen)
}

/// Unit vector pointing along azimuth `az_deg` and zenith `zen_deg`.
pub fn unit_vector(az_deg: f64, zen_deg: f64) -> Vec3 {
    let (a, z) = (az_deg.to_radians(), zen_deg.to_radians());
    Vec3::new(z.sin() * a.cos(), z.sin() * a.sin(), z.cos())
}

/// The spherical unit vector theta-hat (direction of growing zenith) at
/// direction `d`: the field of a vertically polarised antenna.
pub fn theta_hat(d: Vec3) -> Vec3 {
    let d = d.normalized();
    let zen = d.z.clamp(-1.0, 1.0).acos();
    let az = d.y.atan2(d.x);
    Vec3::new(zen.cos() * az.cos(), zen.cos() * az.sin(), -zen.sin())
}

/// The spherical unit vector phi-hat (direction of growing azimuth) at
/// direction `d`: the field of a horizontally polarised antenna.
pub fn phi_hat(d: Vec3) -> Vec3 {
    let az = d.y.atan2(d.x);
    Vec3::new(-az.sin(), az.cos(), 0.0)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_reciprocal_theta_hat() {
        let d = unit_vector(30.0, 80.0);
        let (az, zen) = direction_angles_deg(d);
        assert!((az - 30.0).abs() < 1e-9 && (zen - 80.0).abs() < 1e-9);
        // theta-hat is the same vector seen from either end of a ray.
        let a = theta_hat(d);
        let b = theta_hat(-d);
        assert!((a - b).norm() < 1e-12);
        assert!(a.dot(d).abs() < 1e-12);
    }
}
