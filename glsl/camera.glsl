// Camera rays: box pixel filter (uniform within the pixel); perspective with an optional
// thin lens, or orthographic (parallel rays from the image plane, glTF xmag/ymag).
#ifndef CAMERA_GLSL
#define CAMERA_GLSL

#include "scene.glsl"
#include "sampling.glsl"

// (jitter.x, jitter.y) in [0,1)^2 within pixel; lens in [0,1)^2.
void generate_camera_ray(uint pixel, vec2 jitter, vec2 lens, out vec3 origin, out vec3 direction) {
    uint px = pixel % frame.width;
    uint py = pixel / frame.width;
    float x = 2.0 * ((float(px) + jitter.x) / float(frame.width)) - 1.0;
    float y = 1.0 - 2.0 * ((float(py) + jitter.y) / float(frame.height));
    if (frame.projection == PROJECTION_ORTHOGRAPHIC) {
        origin = frame.camera_origin + x * frame.camera_right + y * frame.camera_up;
        direction = frame.camera_forward;
        return;
    }
    direction = normalize(frame.camera_forward + x * frame.camera_right + y * frame.camera_up);
    origin = frame.camera_origin;
    if (frame.lens_radius > 0.0) {
        vec3 focus = origin + direction * (frame.focus_distance / dot(direction, frame.camera_forward));
        vec2 d = frame.lens_radius * sample_disk(lens.x, lens.y);
        origin += d.x * normalize(frame.camera_right) + d.y * normalize(frame.camera_up);
        direction = normalize(focus - origin);
    }
}

// Area of the image plane at unit distance from a pinhole (its half extents are
// camera_right and camera_up).
float image_plane_area() {
    return 4.0 * length(frame.camera_right) * length(frame.camera_up);
}

// The pinhole's importance toward a direction at cos_theta from the view axis, which is
// also the solid-angle pdf of generate_camera_ray choosing it: the image plane point is
// uniform over area A, and dA / dw = 1 / cos^3 (Veach §10.2, pbrt-v4 PerspectiveCamera::We,
// normalized over the whole image: a pixel's importance is this times the pixel count).
float camera_importance(float cos_theta) {
    return 1.0 / (image_plane_area() * cos_theta * cos_theta * cos_theta);
}

// Where the pinhole sees point p (BDPT t = 1, light tracing): its pixel and the cosine
// at the camera; false when p is behind the camera or outside the image. Inverts
// generate_camera_ray: p = origin + z (forward + x right + y up).
bool camera_raster(vec3 p, out uint pixel, out float cos_theta) {
    vec3 v = p - frame.camera_origin;
    float z = dot(v, frame.camera_forward);
    pixel = 0u;
    cos_theta = 0.0;
    if (!(z > 0.0)) {
        return false;
    }
    float x = dot(v, frame.camera_right) / (z * dot(frame.camera_right, frame.camera_right));
    float y = dot(v, frame.camera_up) / (z * dot(frame.camera_up, frame.camera_up));
    if (!(abs(x) < 1.0) || !(abs(y) < 1.0)) {
        return false;
    }
    uint px = min(uint((x + 1.0) * 0.5 * float(frame.width)), frame.width - 1u);
    uint py = min(uint((1.0 - y) * 0.5 * float(frame.height)), frame.height - 1u);
    pixel = py * frame.width + px;
    cos_theta = z / length(v);
    return true;
}

#endif
