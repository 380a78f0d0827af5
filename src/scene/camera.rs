//! The pinhole / thin-lens camera description.

use glam::Vec3;

/// A perspective camera in scene coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub position: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view in radians (glTF yfov).
    pub yfov: f32,
    /// Thin-lens radius; 0 is a pinhole.
    pub aperture_radius: f32,
    /// Distance to the plane in focus (used when `aperture_radius > 0`).
    pub focus_distance: f32,
}

impl Default for Camera {
    fn default() -> Self {
        Self {
            position: Vec3::new(0.0, 0.0, 1.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            yfov: 45f32.to_radians(),
            aperture_radius: 0.0,
            focus_distance: 1.0,
        }
    }
}

impl Camera {
    /// A camera on +z of the bounds' centre, far enough for the bounding sphere to fit
    /// a 45 degree vertical field of view.
    pub fn framing((lo, hi): (Vec3, Vec3)) -> Self {
        let centre = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-6);
        let yfov = 45f32.to_radians();
        let distance = radius / (yfov * 0.5).sin();
        Self {
            position: centre + Vec3::new(0.0, 0.0, distance),
            target: centre,
            up: Vec3::Y,
            yfov,
            aperture_radius: 0.0,
            focus_distance: distance,
        }
    }

    /// Unit forward, and right/up scaled to the half extents of the image plane at unit
    /// distance for an image of `aspect` = width / height. `None` if the camera is
    /// degenerate (target at the position, up parallel to the view, fov out of range).
    pub fn basis(&self, aspect: f32) -> Option<(Vec3, Vec3, Vec3)> {
        let forward = (self.target - self.position).normalize_or_zero();
        let right = forward.cross(self.up).normalize_or_zero();
        if forward == Vec3::ZERO || right == Vec3::ZERO {
            return None;
        }
        if !(self.yfov > 0.0 && self.yfov < std::f32::consts::PI) {
            return None;
        }
        let up = right.cross(forward);
        let half_h = (self.yfov * 0.5).tan();
        Some((forward, right * half_h * aspect, up * half_h))
    }
}
