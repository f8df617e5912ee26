//! Vector type aliases and the angle helpers shared by the simulator, so no other module names glam.

/// A 2D vector or point in metres, in the arena's absolute frame unless said otherwise.
pub type Vec2 = glam::DVec2;

/// Wraps an angle in degrees into the half-open interval (-180, 180].
///
/// ```
/// use qcm_sim::math::wrap_deg;
/// assert_eq!(wrap_deg(190.0), -170.0);
/// assert_eq!(wrap_deg(-180.0), 180.0);
/// assert_eq!(wrap_deg(540.0), 180.0);
/// ```
pub fn wrap_deg(angle_deg: f64) -> f64 {
    // `rem_euclid` lies in [0, 360] (360 only through rounding of tiny negative angles),
    // so one subtraction lands every value in (-180, 180].
    let r = angle_deg.rem_euclid(360.0);
    if r > 180.0 { r - 360.0 } else { r }
}

/// The unit vector pointing along `heading_deg` (0 = +x, counter-clockwise positive).
pub fn unit_from_deg(heading_deg: f64) -> Vec2 {
    let (sin, cos) = heading_deg.to_radians().sin_cos();
    Vec2::new(cos, sin)
}

/// Egocentric polar coordinates of `target` seen from `origin` facing `heading_deg`:
/// the distance in metres and the bearing in degrees in (-180, 180], positive to the left.
///
/// ```
/// use qcm_sim::math::{polar_from, Vec2};
/// // Facing +y, a point on -x lies to the left.
/// let (dist_m, bearing_deg) = polar_from(Vec2::ZERO, 90.0, Vec2::new(-2.0, 0.0));
/// assert!((dist_m - 2.0).abs() < 1e-12 && (bearing_deg - 90.0).abs() < 1e-9);
/// ```
pub fn polar_from(origin: Vec2, heading_deg: f64, target: Vec2) -> (f64, f64) {
    let offset = target - origin;
    let ahead = unit_from_deg(heading_deg);
    // Components along the heading (+x of the robot frame) and to its left (+y).
    let local_x = ahead.dot(offset);
    let local_y = ahead.perp_dot(offset);
    let bearing_deg = wrap_deg(local_y.atan2(local_x).to_degrees());
    (offset.length(), bearing_deg)
}
