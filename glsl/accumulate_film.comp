// Adds a finished batch's sample results to the f64 film. One invocation per pixel of
// the batch sums that pixel's slots in sample order, so the film is the same sum of
// the same per-sample values whatever lanes ran them, and however the samples were cut
// into batches.
#version 460
#extension GL_EXT_shader_explicit_arithmetic_types_float64 : require
#include "layout.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
layout(push_constant) uniform Push { DispatchParams dispatch; };
layout(scalar, set = 0, binding = BINDING_SAMPLE_RESULTS) readonly buffer SampleResults { SampleResult sample_results[]; };
layout(scalar, set = 0, binding = BINDING_FILM) buffer Film { FilmPixel film[]; };

void main() {
    uint i = gl_GlobalInvocationID.x;
    if (i >= dispatch.pixel_count) {
        return;
    }
    uint pixel = dispatch.pixel_offset + i;
    FilmPixel f = film[pixel];
    for (uint k = 0u; k < dispatch.sample_count; k++) {
        SampleResult r = sample_results[k * dispatch.pixel_count + i];
        f.radiance_sum += dvec3(r.radiance_sum);
        f.paths += double(r.paths);
    }
    film[pixel] = f;
}
