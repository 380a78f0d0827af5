// Ray traversal of obvhs's compressed wide BVH8 (Ylitie, Karras, Laine 2017) and the
// watertight ray-triangle test (Woop, Benthin, Wald 2013). src/scene/trace.rs is the
// CPU twin of the triangle test; tests/gpu_traversal.rs compares the two hit for hit.
#ifndef BVH_GLSL
#define BVH_GLSL

#extension GL_EXT_shader_explicit_arithmetic_types_float64 : require

#include "scene.glsl"

// The traversal stack holds one node group per ancestor with internal children left:
// the host sizes it to what the scene's BVH can need, BVH_STACK_SIZE at the least
// (src/render/shared.rs).
layout(constant_id = SPEC_BVH_STACK_ENTRIES) const uint BVH_STACK_ENTRIES = BVH_STACK_SIZE;
// The traversal's pass (trace_bvh below): true, one triangle test a pass ("if-if"); false,
// all of a node's ("while-while"): `GpuOptions::traversal_if_if`, if-if on GPUs.
layout(constant_id = SPEC_BVH_IF_IF) const bool BVH_IF_IF = true;

#ifdef PROFILE_CYCLES
#extension GL_KHR_shader_subgroup_ballot : require
#endif

#ifdef PROFILE_CYCLES
// What the cycle profile's pipeline counts (shared.rs profile_cycles): bit 0 its
// sections' cycles (trace_paths.comp), bit 1 its traversal steps. Counting steps costs
// more than timing: a pipeline does one or the other, or both.
layout(constant_id = 2) const uint CYCLE_PROFILE = 0u;
const bool TIMES_SECTIONS = (CYCLE_PROFILE & CYCLE_PROFILE_SECTIONS) != 0u;
const bool COUNTS_STEPS = (CYCLE_PROFILE & CYCLE_PROFILE_STEPS) != 0u;
// The traversal steps: each node visit and triangle test counts once for the lanes
// that run it together, with their number, so that lanes / steps is the traversal's
// SIMD width. The counts are the elected lane's; trace_paths.comp sums them over the
// subgroup.
uint bvh_node_steps = 0u;
uint bvh_node_lanes = 0u;
uint bvh_triangle_steps = 0u;
uint bvh_triangle_lanes = 0u;
#define BVH_COUNT_STEP(steps, lanes)                                      \
    if (COUNTS_STEPS) {                                                   \
        uint running = subgroupBallotBitCount(subgroupBallot(true));     \
        if (subgroupElect()) {                                            \
            steps += 1u;                                                  \
            lanes += running;                                             \
        }                                                                 \
    }
#else
#define BVH_COUNT_STEP(steps, lanes)
#endif

// TriangleHit (layout.glsl): t, the BVH-order triangle (0xffffffff on a miss), and
// the barycentric weights b1, b2 of v1, v2.

// Per-ray constants of the watertight test (§3 of Woop et al.). The test reads a[kx],
// a[ky], a[kz] by dynamic index; two bit-identical forms without it (selects; sums of
// products with per-ray rows) took 64 bytes off trace_rays' local memory but moved PR
// by -2% to +2% on an H100, and are not kept (docs/results/gpu/h100-wave12, 211655e).
struct WatertightRay {
    vec3 origin;
    int kx;
    int ky;
    int kz;
    vec3 shear;  // Sx, Sy, Sz
};

int max_dimension(vec3 v) {
    return (v.x > v.y) ? ((v.x > v.z) ? 0 : 2) : ((v.y > v.z) ? 1 : 2);
}

WatertightRay make_watertight_ray(vec3 origin, vec3 direction) {
    WatertightRay r;
    r.origin = origin;
    r.kz = max_dimension(abs(direction));
    r.kx = (r.kz + 1) % 3;
    r.ky = (r.kx + 1) % 3;
    if (direction[r.kz] < 0.0) {
        int t = r.kx;
        r.kx = r.ky;
        r.ky = t;
    }
    r.shear = vec3(direction[r.kx], direction[r.ky], 1.0) / direction[r.kz];
    return r;
}

// Hit distance in (tmin, tmax) or -1. `precise` keeps the edge functions free of
// fused multiply-adds, so neighbours evaluate a shared edge to exactly opposite values.
// PATHREGEN_GLSL_DEFINES=BVH_IMPRECISE drops it, only to measure what it costs: that
// build is not watertight.
#ifdef BVH_IMPRECISE
#define PRECISE
#else
#define PRECISE precise
#endif
float intersect_triangle(WatertightRay r, Triangle tri, float tmin, float tmax, out float b1, out float b2) {
    PRECISE vec3 a = tri.v0.xyz - r.origin;
    PRECISE vec3 b = tri.v1.xyz - r.origin;
    PRECISE vec3 c = tri.v2.xyz - r.origin;
    PRECISE float ax = a[r.kx] - r.shear.x * a[r.kz];
    PRECISE float ay = a[r.ky] - r.shear.y * a[r.kz];
    PRECISE float bx = b[r.kx] - r.shear.x * b[r.kz];
    PRECISE float by = b[r.ky] - r.shear.y * b[r.kz];
    PRECISE float cx = c[r.kx] - r.shear.x * c[r.kz];
    PRECISE float cy = c[r.ky] - r.shear.y * c[r.kz];
    PRECISE float u = cx * by - cy * bx;
    PRECISE float v = ax * cy - ay * cx;
    PRECISE float w = bx * ay - by * ax;
    if (u == 0.0 || v == 0.0 || w == 0.0) {
        // On an edge in single precision: decide in double (§3.4).
        u = float(double(cx) * double(by) - double(cy) * double(bx));
        v = float(double(ax) * double(cy) - double(ay) * double(cx));
        w = float(double(bx) * double(ay) - double(by) * double(ax));
    }
    if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) {
        return -1.0;
    }
    PRECISE float det = u + v + w;
    if (det == 0.0) {
        return -1.0;  // degenerate (zero-area) triangle, or the ray lies in its plane
    }
    PRECISE float az = r.shear.z * a[r.kz];
    PRECISE float bz = r.shear.z * b[r.kz];
    PRECISE float cz = r.shear.z * c[r.kz];
    PRECISE float t_scaled = u * az + v * bz + w * cz;
    float sign_det = det < 0.0 ? -1.0 : 1.0;
    float ts = t_scaled * sign_det;
    float ad = det * sign_det;
    if (ts <= tmin * ad || ts >= tmax * ad) {
        return -1.0;
    }
    float inv_det = 1.0 / det;
    b1 = v * inv_det;
    b2 = w * inv_det;
    return t_scaled * inv_det;
}

// Reciprocal that stays finite for zero components, so slab tests never form 0 * inf.
vec3 safe_reciprocal(vec3 d) {
    const float tiny = 1e-30;
    vec3 s = vec3(d.x < 0.0 ? -tiny : tiny, d.y < 0.0 ? -tiny : tiny, d.z < 0.0 ? -tiny : tiny);
    vec3 dd = vec3(abs(d.x) < tiny ? s.x : d.x, abs(d.y) < tiny ? s.y : d.y, abs(d.z) < tiny ? s.z : d.z);
    return 1.0 / dd;
}

uint ray_octant_inv4(vec3 d) {
    return (d.x < 0.0 ? 0u : 0x04040404u) | (d.y < 0.0 ? 0u : 0x02020202u) | (d.z < 0.0 ? 0u : 0x01010101u);
}

uint extract_byte(uint word, uint i) {
    return (word >> (i * 8u)) & 0xffu;
}

// Byte i of `word` as a float (exact for 0..255). The byte as the mantissa of 2^23, less
// 2^23, was 8-11% slower on an H200 (docs/results/gpu/h200-wave15).
float byte_float(uint word, uint i) {
    return float(extract_byte(word, i));
}

// Intersects the ray with the eight children of a node; returns obvhs's hit mask: bits
// 24..31 internal children by traversal priority, bits 0..23 leaf triangles.
uint intersect_node(uint node, vec3 origin, vec3 inv_dir, uint oct_inv4, float tmin, float tmax, out uint child_base,
                    out uint primitive_base, out uint imask) {
    uvec4 n0 = bvh_node_word(node * 5u + 0u);
    uvec4 n1 = bvh_node_word(node * 5u + 1u);
    uvec4 n2 = bvh_node_word(node * 5u + 2u);
    uvec4 n3 = bvh_node_word(node * 5u + 3u);
    uvec4 n4 = bvh_node_word(node * 5u + 4u);
    vec3 p = uintBitsToFloat(n0.xyz);
    vec3 extent = uintBitsToFloat(uvec3(n0.w & 0xffu, (n0.w >> 8u) & 0xffu, (n0.w >> 16u) & 0xffu) << 23u);
    imask = n0.w >> 24u;
    child_base = n1.x;
    primitive_base = n1.y;
    vec3 scaled_inv_dir = extent * inv_dir;
    vec3 scaled_origin = (p - origin) * inv_dir;

    uint hit_mask = 0u;
    for (uint half_ = 0u; half_ < 2u; half_++) {
        uint meta = half_ == 0u ? n1.z : n1.w;
        uint is_inner = (meta & (meta << 1u)) & 0x10101010u;
        uint inner_mask = (is_inner >> 4u) * 0xffu;
        uint bit_index4 = (meta ^ (oct_inv4 & inner_mask)) & 0x1f1f1f1fu;
        uint child_bits4 = (meta >> 5u) & 0x07070707u;
        uint lo_x = half_ == 0u ? n2.x : n2.y;
        uint hi_x = half_ == 0u ? n2.z : n2.w;
        uint lo_y = half_ == 0u ? n3.x : n3.y;
        uint hi_y = half_ == 0u ? n3.z : n3.w;
        uint lo_z = half_ == 0u ? n4.x : n4.y;
        uint hi_z = half_ == 0u ? n4.z : n4.w;
        // The near and far planes' words, picked once per half by the ray's signs
        // rather than per child and axis: 5-7% more rays/s and 1-2 fewer registers on
        // an H100 (docs/results/gpu/h100-wave7).
        uint near_x = inv_dir.x < 0.0 ? hi_x : lo_x;
        uint far_x = inv_dir.x < 0.0 ? lo_x : hi_x;
        uint near_y = inv_dir.y < 0.0 ? hi_y : lo_y;
        uint far_y = inv_dir.y < 0.0 ? lo_y : hi_y;
        uint near_z = inv_dir.z < 0.0 ? hi_z : lo_z;
        uint far_z = inv_dir.z < 0.0 ? lo_z : hi_z;
        for (uint i = 0u; i < 4u; i++) {
            vec3 q_near = vec3(byte_float(near_x, i), byte_float(near_y, i), byte_float(near_z, i));
            vec3 q_far = vec3(byte_float(far_x, i), byte_float(far_y, i), byte_float(far_z, i));
            vec3 t_near = q_near * scaled_inv_dir + scaled_origin;
            vec3 t_far = q_far * scaled_inv_dir + scaled_origin;
            float t0 = max(max(t_near.x, t_near.y), max(t_near.z, tmin));
            // Robust slab test (Ize 2013): widen the far distance by 1 + 2 gamma_3 so
            // rounding never culls a box, flat child boxes of axis-aligned walls included.
            float t1 = min(min(t_far.x, t_far.y), t_far.z) * 1.0000008;
            t1 = min(t1, tmax);
            if (t0 <= t1) {
                hit_mask |= extract_byte(child_bits4, i) << extract_byte(bit_index4, i);
            }
        }
    }
    return hit_mask;
}

// The work of a traversal step, shared by its two loops below (trace_bvh, bvh_step).
// Tests triangle `prim`; a hit in (tmin, hit.t) that the ray does not pass by alpha
// (textures.glsl) becomes `hit`. Alpha-masked and blended triangles are tested where
// the ray meets them, so both closest and any hit (shadow rays) skip what it passes.
bool bvh_test_triangle(uint prim, WatertightRay wray, vec3 origin, vec3 direction, float tmin,
                       inout TriangleHit hit) {
    float b1, b2;
    float t = intersect_triangle(wray, load_triangle(prim), tmin, hit.t, b1, b2);
    if (t >= 0.0 && !(HAS_ALPHA && alpha_passes(prim, b1, b2, origin, direction))) {
        hit.t = t;
        hit.triangle = prim;
        hit.b1 = b1;
        hit.b2 = b2;
        return true;
    }
    return false;
}

// Takes the nearest internal child (by traversal priority) out of node group `group`
// and returns its node.
uint bvh_take_child(inout uvec2 group, uint oct_inv4) {
    uint hits_imask = group.y;
    uint child_offset = uint(findMSB(hits_imask));
    group.y &= ~(1u << child_offset);
    uint slot = (child_offset - 24u) ^ (oct_inv4 & 0xffu);
    return group.x + uint(bitCount(hits_imask & ~(0xffffffffu << slot)));
}

// Intersects node `node`: the node group of its internal children the ray hits, and
// the triangle group of its leaf triangles the ray hits.
void bvh_visit(uint node, vec3 origin, vec3 inv_dir, uint oct_inv4, float tmin, float tmax, out uvec2 node_group,
               out uvec2 primitive_group) {
    uint child_base, primitive_base, imask;
    uint mask = intersect_node(node, origin, inv_dir, oct_inv4, tmin, tmax, child_base, primitive_base, imask);
    node_group = uvec2(child_base, (mask & 0xff000000u) | imask);
    primitive_group = uvec2(primitive_base, mask & 0x00ffffffu);
}

// The traversal's pass (both loops below, trace_bvh and bvh_step) is Aila and Laine's
// "if-if" (2009, §3) over CWBVH's node and triangle groups: it tests at most one
// triangle and visits at most one node, so that the lanes with triangles to test and
// the lanes with nodes to visit run one pass together. A visited node's triangles wait
// in a second slot while the first still has some; a lane with both full skips the
// pass's node visit. Against testing each node's triangles at once before the next node
// (their "while-while", obvhs's order; BVH_IF_IF false): Sibenik +18% and Sponza +22%
// on PR, random rays with refilling lanes +25%; the Cornell box's PR +1%, but its
// traversal alone -3..-14% (docs/results/gpu/h100-wave14). Lanes busy per triangle test
// on Sibenik and Sponza: 3 -> 7 of 32. Three slots, or two tests a pass, lost on PR
// there, and so did while-while for shadow rays alone (PR -4..-6% on an H200,
// docs/results/gpu/h200-wave15). On lavapipe if-if makes the Cornell box's PR take 11%
// longer to Mitsuba's error (scripts/cpu-peer.sh), and CPU devices keep while-while.
// Hits are the same: only the order of a ray's tests changes, which can pick the other
// of two triangles hit at exactly the same distance.
// Triangle postponing (Ylitie et al. 2017 §4) needs the subgroup's view in the loop,
// whose ballots cost the megakernels 2.4-2.9x on an H100 (h100-wave13), and is no
// longer an experiment here.

// Tests the next triangle of `primitive_group`; once that group is done, the pending
// group takes its place. True on a hit, which then is `hit`.
bool bvh_test_next(inout uvec2 primitive_group, inout uvec2 pending_group, WatertightRay wray, vec3 origin,
                   vec3 direction, float tmin, inout TriangleHit hit) {
    uint local = uint(findMSB(primitive_group.y));
    primitive_group.y &= ~(1u << local);
    bool hits = bvh_test_triangle(primitive_group.x + local, wray, origin, direction, tmin, hit);
    if (primitive_group.y == 0u) {
        primitive_group = pending_group;
        pending_group = uvec2(0u);
    }
    return hits;
}

// A visited node's triangle group into the first free slot.
void bvh_hold_triangles(uvec2 node_triangles, inout uvec2 primitive_group, inout uvec2 pending_group) {
    if (primitive_group.y == 0u) {
        primitive_group = node_triangles;
    } else {
        pending_group = node_triangles;
    }
}

// Closest hit (any_hit false) or any hit (true) in (tmin, tmax): one whole traversal,
// its state in local variables (the megakernels, the wavefront, one lane per ray).
// Children go by obvhs's traversal priority, as on the CPU. bvh_step is the same pass,
// stepped; the megakernels keep this form, 1.5-2% faster there than the step's private
// globals (docs/results/gpu/h100-wave7).
TriangleHit trace_bvh(vec3 origin, vec3 direction, float tmin, float tmax, bool any_hit) {
    TriangleHit hit;
    hit.t = tmax;
    hit.triangle = 0xffffffffu;
    hit.b1 = 0.0;
    hit.b2 = 0.0;
    if (bvh_node_count() == 0u) {
        return hit;
    }
    WatertightRay wray = make_watertight_ray(origin, direction);
    vec3 inv_dir = safe_reciprocal(direction);
    uint oct_inv4 = ray_octant_inv4(direction);
    uvec2 stack[BVH_STACK_ENTRIES];
    uint sp = 0u;
    uvec2 current_group = uvec2(0u, 0x80000000u);
    uvec2 primitive_group = uvec2(0u);
    uvec2 pending_group = uvec2(0u);
    while (true) {
        if ((current_group.y & 0xff000000u) == 0u && sp > 0u && pending_group.y == 0u) {
            current_group = stack[--sp];
        }
        if (primitive_group.y != 0u) {
            do {
                BVH_COUNT_STEP(bvh_triangle_steps, bvh_triangle_lanes)
                if (bvh_test_next(primitive_group, pending_group, wray, origin, direction, tmin, hit) && any_hit) {
                    return hit;
                }
            } while (!BVH_IF_IF && primitive_group.y != 0u);
        }
        if ((current_group.y & 0xff000000u) != 0u && pending_group.y == 0u) {
            uint node = bvh_take_child(current_group, oct_inv4);
            if ((current_group.y & 0xff000000u) != 0u && sp < BVH_STACK_ENTRIES) {
                stack[sp++] = current_group;
            }
            BVH_COUNT_STEP(bvh_node_steps, bvh_node_lanes)
            uvec2 node_triangles;
            bvh_visit(node, origin, inv_dir, oct_inv4, tmin, hit.t, current_group, node_triangles);
            bvh_hold_triangles(node_triangles, primitive_group, pending_group);
        } else if (primitive_group.y == 0u && (current_group.y & 0xff000000u) == 0u && sp == 0u) {
            break;
        }
    }
    return hit;
}

// trace_bvh's loop as a state private to the invocation and a step, so that
// trace_rays.comp's refilling lanes can start a new ray whenever one ends.
vec3 bvh_origin;
vec3 bvh_direction;
float bvh_tmin;
WatertightRay bvh_wray;
vec3 bvh_inv_dir;
uint bvh_oct_inv4;
uvec2 bvh_stack[BVH_STACK_ENTRIES];
uint bvh_sp;
uvec2 bvh_current_group;
uvec2 bvh_primitive_group;
TriangleHit bvh_hit;  // the closest hit so far; its t is the ray's tmax
uvec2 bvh_pending_group;

void bvh_start(vec3 origin, vec3 direction, float tmin, float tmax) {
    bvh_origin = origin;
    bvh_direction = direction;
    bvh_tmin = tmin;
    bvh_hit.t = tmax;
    bvh_hit.triangle = 0xffffffffu;
    bvh_hit.b1 = 0.0;
    bvh_hit.b2 = 0.0;
    bvh_wray = make_watertight_ray(origin, direction);
    bvh_inv_dir = safe_reciprocal(direction);
    bvh_oct_inv4 = ray_octant_inv4(direction);
    bvh_sp = 0u;
    // An empty BVH has no root: the first step ends the traversal.
    bvh_current_group = uvec2(0u, bvh_node_count() == 0u ? 0u : 0x80000000u);
    bvh_primitive_group = uvec2(0u);
    bvh_pending_group = uvec2(0u);
}

// One pass of trace_bvh's loop. False once the traversal is over; bvh_hit holds its
// result.
bool bvh_step(bool any_hit) {
    if ((bvh_current_group.y & 0xff000000u) == 0u && bvh_sp > 0u && bvh_pending_group.y == 0u) {
        bvh_current_group = bvh_stack[--bvh_sp];
    }
    if (bvh_primitive_group.y != 0u) {
        do {
            if (bvh_test_next(bvh_primitive_group, bvh_pending_group, bvh_wray, bvh_origin, bvh_direction, bvh_tmin,
                              bvh_hit)
                && any_hit) {
                return false;
            }
        } while (!BVH_IF_IF && bvh_primitive_group.y != 0u);
    }
    if ((bvh_current_group.y & 0xff000000u) != 0u && bvh_pending_group.y == 0u) {
        uint node = bvh_take_child(bvh_current_group, bvh_oct_inv4);
        if ((bvh_current_group.y & 0xff000000u) != 0u && bvh_sp < BVH_STACK_ENTRIES) {
            bvh_stack[bvh_sp++] = bvh_current_group;
        }
        uvec2 node_triangles;
        bvh_visit(node, bvh_origin, bvh_inv_dir, bvh_oct_inv4, bvh_tmin, bvh_hit.t, bvh_current_group, node_triangles);
        bvh_hold_triangles(node_triangles, bvh_primitive_group, bvh_pending_group);
    }
    // Over once nothing is left, so that a refilling lane takes its next ray this step.
    return bvh_primitive_group.y != 0u || (bvh_current_group.y & 0xff000000u) != 0u || bvh_sp > 0u;
}

TriangleHit trace_closest(vec3 origin, vec3 direction, float tmax) {
    return trace_bvh(origin, direction, 0.0, tmax, false);
}

bool trace_any(vec3 origin, vec3 direction, float tmax) {
    return trace_bvh(origin, direction, 0.0, tmax, true).triangle != 0xffffffffu;
}

// Offset a ray origin off a surface along the geometric normal n (pointing to the side
// the ray leaves): Wächter and Binder, Ray Tracing Gems ch. 6. The near-origin branch
// scales with the scene extent so tiny scenes are not offset by a fixed distance.
vec3 offset_ray_origin(vec3 p, vec3 n) {
    const float int_scale = 256.0;
    float float_scale = frame.scene_scale * (1.0 / 65536.0);
    float origin_band = frame.scene_scale * (1.0 / 32.0);
    ivec3 of_i = ivec3(int_scale * n);
    vec3 p_i = vec3(intBitsToFloat(floatBitsToInt(p.x) + (p.x < 0.0 ? -of_i.x : of_i.x)),
                    intBitsToFloat(floatBitsToInt(p.y) + (p.y < 0.0 ? -of_i.y : of_i.y)),
                    intBitsToFloat(floatBitsToInt(p.z) + (p.z < 0.0 ? -of_i.z : of_i.z)));
    return vec3(abs(p.x) < origin_band ? p.x + float_scale * n.x : p_i.x,
                abs(p.y) < origin_band ? p.y + float_scale * n.y : p_i.y,
                abs(p.z) < origin_band ? p.z + float_scale * n.z : p_i.z);
}

#endif
