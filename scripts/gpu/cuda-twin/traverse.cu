// The CUDA twin of glsl/bvh.glsl's closest-hit traversal: a measurement tool, not part
// of the renderer. It traces the work `pathregen bench --export-traversal DIR` wrote
// (the same CWBVH nodes, triangle records and rays), checks every hit against the one
// our Vulkan kernel found, and times it with CUDA events after a warm-up, so that the
// same algorithm can be timed, profiled (ncu) and varied outside Vulkan. See README.md.
//
// Build: nvcc -O3 -arch=sm_90 -o twin traverse.cu [-D...]. Variants: IMPRECISE (not
// watertight), DECODE_WORDS (near/far words picked once per half node), REFILL=K
// (persistent lanes refilled once K of a warp are idle), MIN_BLOCKS=B (launch bounds:
// B blocks of WORKGROUP a SM, which caps the registers), STACK_ENTRIES, WORKGROUP.
// Run:   ./twin DIR/SCENE SET [repeats] [warm_up_seconds]
#include <cuda_runtime.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

#ifndef STACK_ENTRIES
#define STACK_ENTRIES 32
#endif
#ifndef WORKGROUP
#define WORKGROUP 64
#endif

#define CHECK(x)                                                                        \
    do {                                                                                \
        cudaError_t e_ = (x);                                                           \
        if (e_ != cudaSuccess) {                                                        \
            fprintf(stderr, "%s:%d: %s: %s\n", __FILE__, __LINE__, #x, cudaGetErrorString(e_)); \
            exit(2);                                                                    \
        }                                                                               \
    } while (0)

struct Ray {
    float ox, oy, oz, tmin, dx, dy, dz, tmax;
};
struct Hit {
    float t;
    uint32_t triangle;  // BVH order here; the export holds scene order
};

// bvh.glsl's WatertightRay (Woop, Benthin, Wald 2013, §3).
struct WatertightRay {
    float3 origin;
    int kx, ky, kz;
    float3 shear;
};

__device__ __forceinline__ float comp(float3 v, int k) { return k == 0 ? v.x : (k == 1 ? v.y : v.z); }

__device__ WatertightRay make_watertight_ray(float3 o, float3 d) {
    WatertightRay r;
    r.origin = o;
    float ax = fabsf(d.x), ay = fabsf(d.y), az = fabsf(d.z);
    r.kz = (ax > ay) ? ((ax > az) ? 0 : 2) : ((ay > az) ? 1 : 2);
    r.kx = (r.kz + 1) % 3;
    r.ky = (r.kx + 1) % 3;
    if (comp(d, r.kz) < 0.0f) {
        int t = r.kx;
        r.kx = r.ky;
        r.ky = t;
    }
    float dz = comp(d, r.kz);
    r.shear = make_float3(comp(d, r.kx) / dz, comp(d, r.ky) / dz, 1.0f / dz);
    return r;
}

// `precise` in GLSL: no contraction; the _rn intrinsics are never fused.
#ifdef IMPRECISE
#define SUB(a, b) ((a) - (b))
#define MUL(a, b) ((a) * (b))
#define ADD(a, b) ((a) + (b))
#else
#define SUB(a, b) __fsub_rn(a, b)
#define MUL(a, b) __fmul_rn(a, b)
#define ADD(a, b) __fadd_rn(a, b)
#endif

__device__ float intersect_triangle(const WatertightRay& r, float4 v0, float4 v1, float4 v2, float tmin, float tmax,
                                    float& b1, float& b2) {
    float3 a = make_float3(SUB(v0.x, r.origin.x), SUB(v0.y, r.origin.y), SUB(v0.z, r.origin.z));
    float3 b = make_float3(SUB(v1.x, r.origin.x), SUB(v1.y, r.origin.y), SUB(v1.z, r.origin.z));
    float3 c = make_float3(SUB(v2.x, r.origin.x), SUB(v2.y, r.origin.y), SUB(v2.z, r.origin.z));
    float az_ = comp(a, r.kz), bz_ = comp(b, r.kz), cz_ = comp(c, r.kz);
    float ax = SUB(comp(a, r.kx), MUL(r.shear.x, az_));
    float ay = SUB(comp(a, r.ky), MUL(r.shear.y, az_));
    float bx = SUB(comp(b, r.kx), MUL(r.shear.x, bz_));
    float by = SUB(comp(b, r.ky), MUL(r.shear.y, bz_));
    float cx = SUB(comp(c, r.kx), MUL(r.shear.x, cz_));
    float cy = SUB(comp(c, r.ky), MUL(r.shear.y, cz_));
    float u = SUB(MUL(cx, by), MUL(cy, bx));
    float v = SUB(MUL(ax, cy), MUL(ay, cx));
    float w = SUB(MUL(bx, ay), MUL(by, ax));
    if (u == 0.0f || v == 0.0f || w == 0.0f) {
        u = (float)((double)cx * (double)by - (double)cy * (double)bx);
        v = (float)((double)ax * (double)cy - (double)ay * (double)cx);
        w = (float)((double)bx * (double)ay - (double)by * (double)ax);
    }
    if ((u < 0.0f || v < 0.0f || w < 0.0f) && (u > 0.0f || v > 0.0f || w > 0.0f)) return -1.0f;
    float det = ADD(ADD(u, v), w);
    if (det == 0.0f) return -1.0f;
    float az = MUL(r.shear.z, az_);
    float bz = MUL(r.shear.z, bz_);
    float cz = MUL(r.shear.z, cz_);
    float t_scaled = ADD(ADD(MUL(u, az), MUL(v, bz)), MUL(w, cz));
    float sign_det = det < 0.0f ? -1.0f : 1.0f;
    float ts = t_scaled * sign_det;
    float ad = det * sign_det;
    if (ts <= tmin * ad || ts >= tmax * ad) return -1.0f;
    float inv_det = 1.0f / det;
    b1 = v * inv_det;
    b2 = w * inv_det;
    return t_scaled * inv_det;
}

__device__ __forceinline__ float safe_rcp(float d) {
    const float tiny = 1e-30f;
    float s = d < 0.0f ? -tiny : tiny;
    return 1.0f / (fabsf(d) < tiny ? s : d);
}

__device__ __forceinline__ uint32_t byte_of(uint32_t w, uint32_t i) { return (w >> (i * 8u)) & 0xffu; }

__device__ __forceinline__ uint32_t intersect_node(const uint4* __restrict__ nodes, uint32_t node, float3 origin,
                                                   float3 inv_dir, uint32_t oct_inv4, float tmin, float tmax,
                                                   uint32_t& child_base, uint32_t& primitive_base, uint32_t& imask) {
    uint4 n0 = __ldg(&nodes[node * 5u + 0u]);
    uint4 n1 = __ldg(&nodes[node * 5u + 1u]);
    uint4 n2 = __ldg(&nodes[node * 5u + 2u]);
    uint4 n3 = __ldg(&nodes[node * 5u + 3u]);
    uint4 n4 = __ldg(&nodes[node * 5u + 4u]);
    float3 p = make_float3(__uint_as_float(n0.x), __uint_as_float(n0.y), __uint_as_float(n0.z));
    float3 e = make_float3(__uint_as_float((n0.w & 0xffu) << 23), __uint_as_float(((n0.w >> 8) & 0xffu) << 23),
                           __uint_as_float(((n0.w >> 16) & 0xffu) << 23));
    imask = n0.w >> 24;
    child_base = n1.x;
    primitive_base = n1.y;
    float3 sd = make_float3(e.x * inv_dir.x, e.y * inv_dir.y, e.z * inv_dir.z);
    float3 so = make_float3((p.x - origin.x) * inv_dir.x, (p.y - origin.y) * inv_dir.y, (p.z - origin.z) * inv_dir.z);
    uint32_t hit_mask = 0u;
#pragma unroll
    for (uint32_t h = 0; h < 2; h++) {
        uint32_t meta = h == 0 ? n1.z : n1.w;
        uint32_t is_inner = (meta & (meta << 1)) & 0x10101010u;
        uint32_t inner_mask = (is_inner >> 4) * 0xffu;
        uint32_t bit_index4 = (meta ^ (oct_inv4 & inner_mask)) & 0x1f1f1f1fu;
        uint32_t child_bits4 = (meta >> 5) & 0x07070707u;
        uint32_t lo_x = h == 0 ? n2.x : n2.y, hi_x = h == 0 ? n2.z : n2.w;
        uint32_t lo_y = h == 0 ? n3.x : n3.y, hi_y = h == 0 ? n3.z : n3.w;
        uint32_t lo_z = h == 0 ? n4.x : n4.y, hi_z = h == 0 ? n4.z : n4.w;
#ifdef DECODE_WORDS
        // Near and far words picked once per half by the ray's signs.
        uint32_t nx = inv_dir.x < 0.0f ? hi_x : lo_x, fx = inv_dir.x < 0.0f ? lo_x : hi_x;
        uint32_t ny = inv_dir.y < 0.0f ? hi_y : lo_y, fy = inv_dir.y < 0.0f ? lo_y : hi_y;
        uint32_t nz = inv_dir.z < 0.0f ? hi_z : lo_z, fz = inv_dir.z < 0.0f ? lo_z : hi_z;
#endif
#pragma unroll
        for (uint32_t i = 0; i < 4; i++) {
#ifdef DECODE_WORDS
            float3 qn = make_float3((float)byte_of(nx, i), (float)byte_of(ny, i), (float)byte_of(nz, i));
            float3 qf = make_float3((float)byte_of(fx, i), (float)byte_of(fy, i), (float)byte_of(fz, i));
#else
            float3 ql = make_float3((float)byte_of(lo_x, i), (float)byte_of(lo_y, i), (float)byte_of(lo_z, i));
            float3 qh = make_float3((float)byte_of(hi_x, i), (float)byte_of(hi_y, i), (float)byte_of(hi_z, i));
            float3 qn = make_float3(inv_dir.x < 0.0f ? qh.x : ql.x, inv_dir.y < 0.0f ? qh.y : ql.y,
                                    inv_dir.z < 0.0f ? qh.z : ql.z);
            float3 qf = make_float3(inv_dir.x < 0.0f ? ql.x : qh.x, inv_dir.y < 0.0f ? ql.y : qh.y,
                                    inv_dir.z < 0.0f ? ql.z : qh.z);
#endif
            float tnx = qn.x * sd.x + so.x, tny = qn.y * sd.y + so.y, tnz = qn.z * sd.z + so.z;
            float tfx = qf.x * sd.x + so.x, tfy = qf.y * sd.y + so.y, tfz = qf.z * sd.z + so.z;
            float t0 = fmaxf(fmaxf(tnx, tny), fmaxf(tnz, tmin));
            float t1 = fminf(fminf(tfx, tfy), tfz) * 1.0000008f;
            t1 = fminf(t1, tmax);
            if (t0 <= t1) hit_mask |= byte_of(child_bits4, i) << byte_of(bit_index4, i);
        }
    }
    return hit_mask;
}

#ifndef MIN_BLOCKS
#define MIN_BLOCKS 1
#endif

// One ray's traversal state: bvh.glsl's trace_bvh as a loop-carried state, so that a
// lane can stop after any step and take a new ray.
struct Traversal {
    float3 origin, inv_dir;
    WatertightRay wray;
    float tmin, hit_t;
    uint32_t hit_tri, oct_inv4, sp;
    uint2 current, prims;
    uint2 stack[STACK_ENTRIES];

    __device__ void start(const Ray& ray) {
        origin = make_float3(ray.ox, ray.oy, ray.oz);
        float3 dir = make_float3(ray.dx, ray.dy, ray.dz);
        tmin = ray.tmin;
        hit_t = ray.tmax;
        hit_tri = 0xffffffffu;
        wray = make_watertight_ray(origin, dir);
        inv_dir = make_float3(safe_rcp(dir.x), safe_rcp(dir.y), safe_rcp(dir.z));
        oct_inv4 = (dir.x < 0.0f ? 0u : 0x04040404u) | (dir.y < 0.0f ? 0u : 0x02020202u) |
                   (dir.z < 0.0f ? 0u : 0x01010101u);
        sp = 0;
        current = make_uint2(0u, 0x80000000u);
        prims = make_uint2(0u, 0u);
    }

    // The pending triangles, then one node; false once the traversal is done.
    __device__ bool step(const uint4* __restrict__ nodes, const float4* __restrict__ tris) {
        while (prims.y != 0u) {
            uint32_t local = 31u - __clz(prims.y);
            prims.y &= ~(1u << local);
            uint32_t prim = prims.x + local;
            float b1, b2;
            float t = intersect_triangle(wray, __ldg(&tris[3 * prim]), __ldg(&tris[3 * prim + 1]),
                                         __ldg(&tris[3 * prim + 2]), tmin, hit_t, b1, b2);
            if (t >= 0.0f) {
                hit_t = t;
                hit_tri = prim;
            }
        }
        if ((current.y & 0xff000000u) != 0u) {
            uint32_t hits_imask = current.y;
            uint32_t child_offset = 31u - __clz(hits_imask);
            uint32_t child_index_base = current.x;
            current.y &= ~(1u << child_offset);
            if ((current.y & 0xff000000u) != 0u && sp < STACK_ENTRIES) stack[sp++] = current;
            uint32_t slot = (child_offset - 24u) ^ (oct_inv4 & 0xffu);
            uint32_t relative = __popc(hits_imask & ~(0xffffffffu << slot));
            uint32_t node = child_index_base + relative;
            uint32_t cb, pb, im;
            uint32_t mask = intersect_node(nodes, node, origin, inv_dir, oct_inv4, tmin, hit_t, cb, pb, im);
            current = make_uint2(cb, (mask & 0xff000000u) | im);
            prims = make_uint2(pb, mask & 0x00ffffffu);
        } else {
            current = make_uint2(0u, 0u);
        }
        if (prims.y == 0u && (current.y & 0xff000000u) == 0u) {
            if (sp == 0u) return false;
            current = stack[--sp];
        }
        return true;
    }
};

// One lane per ray (grid-stride), as trace_rays.comp.
__global__ void __launch_bounds__(WORKGROUP, MIN_BLOCKS) trace_closest(const uint4* __restrict__ nodes,
                                                                       const float4* __restrict__ tris,
                                                                       const Ray* __restrict__ rays,
                                                                       Hit* __restrict__ hits, uint32_t n,
                                                                       uint32_t* next_ray) {
    uint32_t stride = gridDim.x * blockDim.x;
    for (uint32_t i = blockIdx.x * blockDim.x + threadIdx.x; i < n; i += stride) {
        Traversal tr;
        tr.start(rays[i]);
        while (tr.step(nodes, tris)) {
        }
        hits[i] = Hit{tr.hit_t, tr.hit_tri};
    }
}

#ifdef REFILL
// Persistent lanes that take a new ray as soon as theirs is done (Aila and Laine 2009,
// §4, "replacing terminated rays"): each step, once at least REFILL lanes of the warp
// are idle, the warp fetches that many rays with one atomic.
__global__ void __launch_bounds__(WORKGROUP, MIN_BLOCKS) trace_refill(const uint4* __restrict__ nodes,
                                                                      const float4* __restrict__ tris,
                                                                      const Ray* __restrict__ rays,
                                                                      Hit* __restrict__ hits, uint32_t n,
                                                                      uint32_t* next_ray) {
    const unsigned full = 0xffffffffu;
    uint32_t lane = threadIdx.x & 31u;
    Traversal tr;
    uint32_t ray_index = 0;
    bool active = false;
    bool pool_open = true;
    while (true) {
        unsigned idle = __ballot_sync(full, !active);
        if (pool_open && __popc(idle) >= REFILL) {
            uint32_t base = 0;
            if (lane == 0) base = atomicAdd(next_ray, (uint32_t)__popc(idle));
            base = __shfl_sync(full, base, 0);
            if (!active) {
                ray_index = base + __popc(idle & ((1u << lane) - 1u));
                if (ray_index < n) {
                    tr.start(rays[ray_index]);
                    active = true;
                }
            }
            if (base + __popc(idle) >= n) pool_open = false;
        }
        if (__ballot_sync(full, active) == 0u) {
            if (!pool_open) break;
            continue;
        }
        if (active && !tr.step(nodes, tris)) {
            hits[ray_index] = Hit{tr.hit_t, tr.hit_tri};
            active = false;
        }
    }
}

#define KERNEL trace_refill
#else
#define KERNEL trace_closest
#endif

static std::vector<char> read_all(const char* dir, const char* name) {
    char path[4096];
    snprintf(path, sizeof path, "%s/%s", dir, name);
    FILE* f = fopen(path, "rb");
    if (!f) {
        fprintf(stderr, "cannot open %s\n", path);
        exit(1);
    }
    fseek(f, 0, SEEK_END);
    long len = ftell(f);
    fseek(f, 0, SEEK_SET);
    std::vector<char> buf(len);
    if (len > 0 && fread(buf.data(), 1, len, f) != (size_t)len) {
        fprintf(stderr, "cannot read %s\n", path);
        exit(1);
    }
    fclose(f);
    return buf;
}

template <class T>
static T* upload(const std::vector<char>& b) {
    T* d = nullptr;
    CHECK(cudaMalloc(&d, std::max<size_t>(b.size(), 16)));
    CHECK(cudaMemcpy(d, b.data(), b.size(), cudaMemcpyHostToDevice));
    return d;
}

int main(int argc, char** argv) {
    if (argc < 3) {
        fprintf(stderr, "usage: %s DIR/SCENE SET [repeats] [warm_up_seconds]\n", argv[0]);
        return 1;
    }
    const char* dir = argv[1];
    const char* set = argv[2];
    int repeats = argc > 3 ? atoi(argv[3]) : 5;
    double warm_up = argc > 4 ? atof(argv[4]) : 0.3;
    char name[256];
    auto nodes_b = read_all(dir, "nodes.bin");
    auto tris_b = read_all(dir, "triangles.bin");
    auto order_b = read_all(dir, "order.bin");
    snprintf(name, sizeof name, "%s.rays", set);
    auto rays_b = read_all(dir, name);
    snprintf(name, sizeof name, "%s.hits", set);
    auto want_b = read_all(dir, name);
    uint32_t n = rays_b.size() / sizeof(Ray);
    if (want_b.size() != n * sizeof(Hit) || nodes_b.size() % 80 != 0 || tris_b.size() % 48 != 0) {
        fprintf(stderr, "%s: the export's sizes do not agree\n", dir);
        return 1;
    }
    uint4* nodes = upload<uint4>(nodes_b);
    float4* tris = upload<float4>(tris_b);
    Ray* rays = upload<Ray>(rays_b);
    Hit* hits = nullptr;
    CHECK(cudaMalloc(&hits, n * sizeof(Hit)));

    cudaFuncAttributes attr;
    CHECK(cudaFuncGetAttributes(&attr, KERNEL));
    int blocks_per_sm = 0;
    CHECK(cudaOccupancyMaxActiveBlocksPerMultiprocessor(&blocks_per_sm, KERNEL, WORKGROUP, 0));
    int sms = 0;
    CHECK(cudaDeviceGetAttribute(&sms, cudaDevAttrMultiProcessorCount, 0));
    uint32_t* next_ray = nullptr;
    CHECK(cudaMalloc(&next_ray, sizeof(uint32_t)));
#ifdef REFILL
    uint32_t grid = blocks_per_sm * sms;  // persistent: as many lanes as the GPU holds
#else
    uint32_t grid = std::min<uint32_t>((n + WORKGROUP - 1) / WORKGROUP, 65535u * 16u);
#endif
    cudaEvent_t e0, e1;
    CHECK(cudaEventCreate(&e0));
    CHECK(cudaEventCreate(&e1));
    auto launch = [&]() -> float {
        CHECK(cudaMemset(next_ray, 0, sizeof(uint32_t)));
        CHECK(cudaEventRecord(e0));
        KERNEL<<<grid, WORKGROUP>>>(nodes, tris, rays, hits, n, next_ray);
        CHECK(cudaEventRecord(e1));
        CHECK(cudaEventSynchronize(e1));
        CHECK(cudaGetLastError());
        float ms = 0;
        CHECK(cudaEventElapsedTime(&ms, e0, e1));
        return ms;
    };
    // Warm up as bench does (src/render/repetition.rs): until warm_up seconds of GPU time
    // have passed and two dispatches agree within 2%.
    double spent = 0;
    float last = launch();
    int warm_dispatches = 1;
    bool settled = false;
    while ((spent < warm_up * 1e3 || !settled) && warm_up > 0 && warm_dispatches < 2000) {
        float ms = launch();
        spent += ms;
        warm_dispatches++;
        settled = fabsf(ms - last) <= 0.02f * last;
        last = ms;
    }
    std::vector<float> times;
    for (int r = 0; r < std::max(repeats, 1); r++) times.push_back(launch());
    std::vector<Hit> got(n);
    CHECK(cudaMemcpy(got.data(), hits, n * sizeof(Hit), cudaMemcpyDeviceToHost));
    const uint32_t* order = (const uint32_t*)order_b.data();
    const Hit* want = (const Hit*)want_b.data();
    uint32_t hit_miss = 0, other_tri = 0, other_t = 0;
    for (uint32_t i = 0; i < n; i++) {
        uint32_t tri = got[i].triangle == 0xffffffffu ? 0xffffffffu : order[got[i].triangle];
        bool gh = tri != 0xffffffffu, wh = want[i].triangle != 0xffffffffu;
        if (gh != wh) hit_miss++;
        else if (gh && tri != want[i].triangle) other_tri++;
        else if (gh && got[i].t != want[i].t) other_t++;
    }
    std::vector<float> sorted = times;
    std::sort(sorted.begin(), sorted.end());
    float best = sorted.front(), median = sorted[sorted.size() / 2];
    printf("%s %s: %u rays, %.1f / %.1f Mrays/s (best / median of %zu), %d registers, %zu B local, "
           "%d blocks of %d a SM, %d warm-up dispatches; vs Vulkan: %u hit/miss, %u other triangle, %u other t\n",
           dir, set, n, n / best / 1e3, n / median / 1e3, times.size(), attr.numRegs, attr.localSizeBytes,
           blocks_per_sm, WORKGROUP, warm_dispatches, hit_miss, other_tri, other_t);
    return 0;
}
