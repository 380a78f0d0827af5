//! The camera description: pinhole / thin-lens perspective, or orthographic.

use glam::Vec3;

/// How camera rays leave the image plane.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum Projection {
    /// Rays from the position through the image plane, `Camera::yfov` vertically (and
    /// the image's aspect horizontally); a thin lens when `aperture_radius > 0`.
    #[default]
    Perspective,
    /// Parallel rays along the view direction from a plane through the position, of
    /// half extents `xmag` (along right) and `ymag` (along up) in scene units, as glTF
    /// defines them: the image shows exactly that rectangle, whatever its aspect.
    Orthographic { xmag: f32, ymag: f32 },
}

impl Projection {
    pub fn name(&self) -> &'static str {
        match self {
            Projection::Perspective => "perspective",
            Projection::Orthographic { .. } => "orthographic",
        }
    }
}

/// A camera in scene coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    pub position: Vec3,
    pub target: Vec3,
    pub up: Vec3,
    /// Vertical field of view in radians (glTF yfov) of a perspective camera.
    pub yfov: f32,
    /// Thin-lens radius; 0 is a pinhole (perspective only).
    pub aperture_radius: f32,
    /// Distance to the plane in focus (used when `aperture_radius > 0`).
    pub focus_distance: f32,
    pub projection: Projection,
}

/// A camera of the scene file, by the name `--camera` and `info` use.
#[derive(Clone, Debug, PartialEq)]
pub struct SceneCamera {
    /// The camera node's name, else the camera's, else "camera N".
    pub name: String,
    pub camera: Camera,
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
            projection: Projection::Perspective,
        }
    }
}

impl Camera {
    /// Turns the view direction by `yaw` radians about `up` and `pitch` radians about
    /// the camera's right axis (positive: left and up), keeping the position and the
    /// distance to the target; pitch stops short of `up` so the frame stays defined.
    pub fn look(&mut self, yaw: f32, pitch: f32) {
        let up = self.up.normalize_or(Vec3::Y);
        let offset = self.target - self.position;
        let distance = offset.length().max(1e-6);
        let forward = offset / distance;
        let elevation = forward.dot(up).clamp(-1.0, 1.0).asin();
        let limit = 89f32.to_radians();
        let pitch = (elevation + pitch).clamp(-limit, limit) - elevation;
        let right = forward.cross(up).normalize_or(Vec3::X);
        let turned = glam::Quat::from_axis_angle(up, yaw)
            * glam::Quat::from_axis_angle(right, pitch)
            * forward;
        self.target = self.position + turned.normalize() * distance;
    }

    /// Moves position and target together by `right`, `up` and `forward` (world
    /// units along the camera's frame; `up` along the camera's up vector).
    pub fn fly(&mut self, right: f32, up: f32, forward: f32) {
        let up_axis = self.up.normalize_or(Vec3::Y);
        let f = (self.target - self.position).normalize_or(Vec3::NEG_Z);
        let r = f.cross(up_axis).normalize_or(Vec3::X);
        let step = r * right + up_axis * up + f * forward;
        self.position += step;
        self.target += step;
    }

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
            projection: Projection::Perspective,
        }
    }

    /// Unit forward, and right/up scaled to the half extents of the image plane for an
    /// image of `aspect` = width / height: at unit distance for a perspective camera, in
    /// scene units (xmag, ymag) for an orthographic one. `None` if the camera is
    /// degenerate (target at the position, up parallel to the view, fov out of range,
    /// extents not positive).
    pub fn basis(&self, aspect: f32) -> Option<(Vec3, Vec3, Vec3)> {
        let forward = (self.target - self.position).normalize_or_zero();
        let right = forward.cross(self.up).normalize_or_zero();
        if forward == Vec3::ZERO || right == Vec3::ZERO {
            return None;
        }
        let up = right.cross(forward);
        match self.projection {
            Projection::Perspective => {
                if !(self.yfov > 0.0 && self.yfov < std::f32::consts::PI) {
                    return None;
                }
                let half_h = (self.yfov * 0.5).tan();
                Some((forward, right * half_h * aspect, up * half_h))
            }
            Projection::Orthographic { xmag, ymag } => {
                let ok = |m: f32| m > 0.0 && m.is_finite();
                (ok(xmag) && ok(ymag)).then_some((forward, right * xmag, up * ymag))
            }
        }
    }

    /// The pinhole ray through image-plane point (`sx`, `sy`) in [-1, 1]^2 (+y up) of an
    /// image of `aspect`: (origin, unit direction), as glsl/camera.glsl makes them.
    pub fn ray(&self, aspect: f32, sx: f32, sy: f32) -> Option<(Vec3, Vec3)> {
        let (f, r, u) = self.basis(aspect)?;
        Some(match self.projection {
            Projection::Perspective => (self.position, (f + r * sx + u * sy).normalize()),
            Projection::Orthographic { .. } => (self.position + r * sx + u * sy, f),
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_turns_in_place_and_fly_moves_the_frame() {
        let mut c = Camera::framing((Vec3::splat(-1.0), Vec3::splat(1.0)));
        let (p, d) = (c.position, (c.target - c.position).length());
        c.look(0.3, -0.2);
        assert!((c.position - p).length() < 1e-6);
        assert!(((c.target - c.position).length() - d).abs() < 1e-4);
        // Pitch is clamped short of the up vector.
        c.look(0.0, 10.0);
        let f = (c.target - c.position).normalize();
        assert!(f.dot(c.up.normalize()) < 89.5f32.to_radians().sin());
        // A level camera (forward perpendicular to up): the frame is orthonormal.
        let mut c = Camera::framing((Vec3::splat(-1.0), Vec3::splat(1.0)));
        let before = c;
        c.fly(1.0, 2.0, 3.0);
        assert!(((c.position - before.position).length() - 14f32.sqrt()).abs() < 1e-4);
        assert!(((c.target - c.position) - (before.target - before.position)).length() < 1e-5);
    }

    #[test]
    fn orthographic_rays_are_parallel_and_span_xmag_ymag() {
        let c = Camera {
            position: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            projection: Projection::Orthographic {
                xmag: 2.0,
                ymag: 1.0,
            },
            ..Camera::default()
        };
        let (o, d) = c.ray(1.0, 1.0, -1.0).unwrap();
        assert_eq!(d, -Vec3::Z);
        assert!((o - Vec3::new(2.0, -1.0, 5.0)).length() < 1e-6, "{o}");
        let bad = Camera {
            projection: Projection::Orthographic {
                xmag: 0.0,
                ymag: 1.0,
            },
            ..c
        };
        assert!(bad.basis(1.0).is_none());
    }
}
