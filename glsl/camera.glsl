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

#endif
