//! Layout probe: the GPU reads every field of every host-GPU struct, each 32-bit word
//! holding a distinct sentinel, and writes the words back in declaration order. Any
//! offset or size that differs between src/render/layout.rs and glsl/layout.glsl shows
//! up as a wrong word; the output buffer starts as 0xFFFFFFFF so "never written" differs
//! from "written zero".

mod common;

use pathregen::render::layout::*;
use pathregen::render::shared::binding;
use std::mem::size_of;

#[test]
fn every_field_of_every_struct_round_trips_through_the_gpu() {
    let ctx = common::gpu();
    // The probe block's order: FilmPixel (8-byte aligned) first, then the rest.
    let sizes = [
        size_of::<FilmPixel>(),
        size_of::<FrameParams>(),
        size_of::<DispatchParams>(),
        size_of::<Triangle>(),
        size_of::<TriangleShading>(),
        size_of::<Material>(),
        size_of::<TextureRef>(),
        size_of::<TriangleUvs>(),
        size_of::<Light>(),
        size_of::<PunctualLight>(),
        size_of::<EnvironmentParams>(),
        size_of::<PathState>(),
        size_of::<SampleResult>(),
        size_of::<Counters>(),
        size_of::<BounceCounters>(),
        size_of::<Ray>(),
        size_of::<Hit>(),
        size_of::<FilterGuide>(),
        size_of::<FilterDispatchParams>(),
        size_of::<BsdfProbeParams>(),
        size_of::<SubpathState>(),
        size_of::<LightVertex>(),
        size_of::<BdptParams>(),
        size_of::<SplatPixel>(),
        size_of::<TriangleHit>(),
        size_of::<ShadowRay>(),
    ];
    let words: usize = sizes.iter().sum::<usize>() / 4;
    // Sentinel i is the bit pattern of the float 1 + i: distinct, and a normal number,
    // so float fields pass through unchanged.
    let input: Vec<u32> = (0..words).map(|i| (1.0f32 + i as f32).to_bits()).collect();
    let probe_in = ctx.create_buffer_with("probe in", &input).unwrap();
    let probe_out = ctx
        .create_buffer("probe out", (words as u64 + 4) * 4)
        .unwrap();
    ctx.fill_buffer(&probe_out, SENTINEL).unwrap();
    let kernel = pathregen::render::kernels::layout_probe(&ctx).unwrap();
    let group = ctx
        .bind_group(
            &kernel,
            &[
                (binding::PROBE_IN, &probe_in),
                (binding::PROBE_OUT, &probe_out),
            ],
        )
        .unwrap();
    ctx.submit(|rec| {
        rec.dispatch(&kernel, &group, &[], 1);
        Ok(())
    })
    .unwrap();
    let out: Vec<u32> = ctx.download(&probe_out).unwrap();
    let mut offset = 0;
    let names = [
        "FilmPixel",
        "FrameParams",
        "DispatchParams",
        "Triangle",
        "TriangleShading",
        "Material",
        "TextureRef",
        "TriangleUvs",
        "Light",
        "PunctualLight",
        "EnvironmentParams",
        "PathState",
        "SampleResult",
        "Counters",
        "BounceCounters",
        "Ray",
        "Hit",
        "FilterGuide",
        "FilterDispatchParams",
        "BsdfProbeParams",
        "SubpathState",
        "LightVertex",
        "BdptParams",
        "SplatPixel",
        "TriangleHit",
        "ShadowRay",
    ];
    for (name, size) in names.iter().zip(sizes) {
        for w in offset..offset + size / 4 {
            assert_eq!(
                out[w],
                input[w],
                "{name}: word {} of the struct came back as {:#x}, expected {:#x}",
                w - offset,
                out[w],
                input[w]
            );
        }
        offset += size / 4;
    }
    assert!(
        out[words..].iter().all(|&w| w == SENTINEL),
        "the probe wrote past the last struct"
    );
    common::assert_clean(&ctx);
}

/// A probed scene buffer: its length in words, and which of its words the probe writes
/// back, in order.
struct Probed(usize, Vec<usize>);

/// The scene arrays that the kernels read through accessors (glsl/scene.glsl and
/// lights.glsl; storage buffers on GPUs, texel buffers on llvmpipe): record 1 of each,
/// read through either build's accessors, comes back word for word in layout.rs's order.
#[test]
fn the_scene_accessors_read_every_field_in_both_builds() {
    // (name, slot, words in the buffer, the words the probe reads back, in order).
    let record = |bytes: usize| Probed(3 * bytes / 4, (bytes / 4..2 * bytes / 4).collect());
    let arrays: Vec<(&str, u32, Probed)> = vec![
        ("BVH node", binding::BVH_NODES, record(80)),
        (
            "Triangle",
            binding::TRIANGLES,
            record(size_of::<Triangle>()),
        ),
        (
            "TriangleShading",
            binding::TRIANGLE_SHADING,
            record(size_of::<TriangleShading>()),
        ),
        (
            "Material",
            binding::MATERIALS,
            record(size_of::<Material>()),
        ),
        ("Light", binding::LIGHTS, record(size_of::<Light>())),
        (
            "TextureRef",
            binding::TEXTURE_REFS,
            record(size_of::<TextureRef>()),
        ),
        (
            "TriangleUvs",
            binding::TRIANGLE_UVS,
            record(size_of::<TriangleUvs>()),
        ),
        // Texels are words; the probe reads words 4 to 7.
        ("texel words", binding::TEXTURES, record(16)),
        (
            "PunctualLight",
            binding::PUNCTUAL_LIGHTS,
            record(size_of::<PunctualLight>()),
        ),
        // Environment texels are three words; the probe reads texel 1.
        (
            "environment texel",
            binding::ENVIRONMENT_MAP,
            Probed(12, (3..6).collect()),
        ),
        // EnvironmentParams, then the first four CDF words.
        (
            "environment tables",
            binding::ENVIRONMENT_TABLES,
            Probed(16, (0..12).collect()),
        ),
    ];
    for texel_reads in [false, true] {
        let ctx = common::gpu_with_reads(Some(texel_reads));
        // Every word of every buffer a distinct normal float (1 + i).
        let mut next = 0u32;
        let inputs: Vec<Vec<u32>> = arrays
            .iter()
            .map(|(_, _, Probed(words, _))| {
                (0..*words)
                    .map(|_| {
                        next += 1;
                        (next as f32).to_bits()
                    })
                    .collect()
            })
            .collect();
        let buffers: Vec<_> = arrays
            .iter()
            .zip(&inputs)
            .map(|((name, _, _), words)| ctx.create_buffer_with(name, words).unwrap())
            .collect();
        let expected: Vec<(&str, usize, u32)> = arrays
            .iter()
            .zip(&inputs)
            .flat_map(|((name, _, Probed(_, read)), words)| {
                read.iter().map(move |&k| (*name, k, words[k]))
            })
            .collect();
        let probe_out = ctx
            .create_buffer("probe out", (expected.len() as u64 + 4) * 4)
            .unwrap();
        ctx.fill_buffer(&probe_out, SENTINEL).unwrap();
        let kernel = pathregen::render::kernels::scene_probe(&ctx).unwrap();
        let mut bound: Vec<(u32, &pathregen::gpu::Buffer)> = arrays
            .iter()
            .zip(&buffers)
            .map(|((_, slot, _), b)| (*slot, b))
            .collect();
        bound.push((binding::PROBE_OUT, &probe_out));
        let group = ctx.bind_group(&kernel, &bound).unwrap();
        ctx.submit(|rec| {
            rec.dispatch(&kernel, &group, &[], 1);
            Ok(())
        })
        .unwrap();
        let out: Vec<u32> = ctx.download(&probe_out).unwrap();
        for (i, &(name, k, want)) in expected.iter().enumerate() {
            assert_eq!(
                out[i], want,
                "texel reads {texel_reads}: {name}: buffer word {k} came back as {:#x}, expected {want:#x}",
                out[i]
            );
        }
        assert!(
            out[expected.len()..].iter().all(|&w| w == SENTINEL),
            "texel reads {texel_reads}: the probe wrote past the last record"
        );
        drop(group);
        common::assert_clean(&ctx);
    }
}
