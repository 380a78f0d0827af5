// Random numbers and the sampling routines of the integrator.
#ifndef SAMPLING_GLSL
#define SAMPLING_GLSL

const float PI = 3.14159265358979323846;
const float INV_PI = 0.31830988618379067154;

// PCG hash (Jarzynski and Olano 2020) for seeding, PCG-RXS-M-XS for streams.
uint pcg_hash(uint v) {
    uint state = v * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

uint next_random(inout uint state) {
    state = state * 747796405u + 2891336453u;
    uint word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

// Uniform in [0, 1): 24 random bits, so 1.0 is never returned.
float random_float(inout uint state) {
    return float(next_random(state) >> 8u) * (1.0 / 16777216.0);
}

// The random stream of one pixel sample: a function of (pixel, sample index, seed)
// only, so a sample is the same whichever lane, batch or device renders it.
uint seed_sample(uint pixel, uint sample_index, uint seed) {
    return pcg_hash(pixel ^ pcg_hash(sample_index ^ pcg_hash(seed)));
}

// The random stream of the BDPT light subpath paired by index with a pixel sample: a
// function of (pixel, sample index, seed) only, like the sample's own, but another
// stream, so a batch's pool of light subpaths does not depend on scheduling.
uint seed_light_path(uint pixel, uint sample_index, uint seed) {
    return pcg_hash(seed_sample(pixel, sample_index, seed) ^ 0x6a09e667u);
}

// Orthonormal basis around unit n (Duff et al. 2017).
void make_basis(vec3 n, out vec3 t, out vec3 b) {
    float s = n.z >= 0.0 ? 1.0 : -1.0;
    float a = -1.0 / (s + n.z);
    float c = n.x * n.y * a;
    t = vec3(1.0 + s * n.x * n.x * a, s * c, -s * n.x);
    b = vec3(c, s + n.y * n.y * a, -n.y);
}

// Cosine-weighted direction around n; pdf = cos(theta) / pi.
vec3 sample_cosine_hemisphere(vec3 n, float u1, float u2, out float pdf) {
    float r = sqrt(u1);
    float phi = 2.0 * PI * u2;
    float z = sqrt(max(0.0, 1.0 - u1));
    vec3 t, b;
    make_basis(n, t, b);
    pdf = z * INV_PI;
    return normalize(t * (r * cos(phi)) + b * (r * sin(phi)) + n * z);
}

// Uniform point on a triangle as barycentric weights of (v1, v2).
vec2 sample_triangle(float u1, float u2) {
    float su = sqrt(u1);
    return vec2(u2 * su, 1.0 - su);
}

// Uniform point on the unit disk (concentric mapping, Shirley and Chiu 1997).
vec2 sample_disk(float u1, float u2) {
    vec2 o = 2.0 * vec2(u1, u2) - 1.0;
    if (o.x == 0.0 && o.y == 0.0) {
        return vec2(0.0);
    }
    float r, theta;
    if (abs(o.x) > abs(o.y)) {
        r = o.x;
        theta = (PI / 4.0) * (o.y / o.x);
    } else {
        r = o.y;
        theta = (PI / 2.0) - (PI / 4.0) * (o.x / o.y);
    }
    return r * vec2(cos(theta), sin(theta));
}

float power_heuristic(float pdf_a, float pdf_b) {
    float a = pdf_a * pdf_a;
    float b = pdf_b * pdf_b;
    return a + b > 0.0 ? a / (a + b) : 0.0;
}

#endif
