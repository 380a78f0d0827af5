//! Shared test support: a validated GPU context, ../shared lookup, statistics.
#![allow(dead_code)]

pub mod bdpt_mis;
pub mod cli;
pub mod gltf;

use pathregen::gpu::{Context, GpuOptions};
use std::path::{Path, PathBuf};

/// A fresh, empty scratch folder of one test (`pathregen-NAME-PID` in the temporary
/// folder), removed with everything in it when the value is dropped.
pub struct Scratch(PathBuf);

impl Scratch {
    pub fn new(name: &str) -> Scratch {
        let d = std::env::temp_dir().join(format!("pathregen-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        Scratch(d)
    }
}

impl std::ops::Deref for Scratch {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.0
    }
}

impl AsRef<Path> for Scratch {
    fn as_ref(&self) -> &Path {
        &self.0
    }
}

impl Drop for Scratch {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// A file in its own [`Scratch`] folder, which lives as long as the value.
pub struct ScratchFile {
    _dir: Scratch,
    path: PathBuf,
}

impl ScratchFile {
    pub fn new(dir: Scratch, path: PathBuf) -> ScratchFile {
        ScratchFile { _dir: dir, path }
    }
}

impl std::ops::Deref for ScratchFile {
    type Target = Path;
    fn deref(&self) -> &Path {
        &self.path
    }
}

impl AsRef<Path> for ScratchFile {
    fn as_ref(&self) -> &Path {
        &self.path
    }
}

/// The largest difference between the pixels of `a` and `b`, in units of
/// 1e-6 + 1e-4 |b| (float rounding between two builds of one estimator): at most 1
/// where they agree.
#[allow(dead_code)]
pub fn worst_pixel_difference(a: &pathregen::output::Image, b: &pathregen::output::Image) -> f64 {
    let mut worst = 0f64;
    for (x, y) in a.pixels.iter().zip(&b.pixels) {
        for c in 0..3 {
            let (x, y) = (x[c] as f64, y[c] as f64);
            worst = worst.max((x - y).abs() / (1e-6 + 1e-4 * y.abs()));
        }
    }
    worst
}

/// The study scene `scenes/study/NAME.gltf` of the repository.
#[allow(dead_code)]
pub fn study_scene(name: &str) -> pathregen::scene::Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("scenes/study/{name}.gltf"));
    pathregen::scene::load_gltf(&path).unwrap_or_else(|e| panic!("{e}"))
}

/// The built-in Cornell box without its ceiling, open to an environment above.
#[allow(dead_code)]
pub fn open_cornell_box() -> pathregen::scene::Scene {
    let mut scene = pathregen::scene::cornell_box();
    // Triangles 4 and 5 are the ceiling.
    scene.triangles.remove(5);
    scene.triangles.remove(4);
    scene
}

/// A Vulkan context with validation layers on. Call [`assert_clean`] at the end: any
/// validation message fails the test.
pub fn gpu() -> Context {
    gpu_with_reads(None)
}

/// As [`gpu`], with the kernels' read-only scene arrays read through texel buffers
/// (`Some(true)`), storage buffers (`Some(false)`) or the device's default (`None`).
pub fn gpu_with_reads(texel_reads: Option<bool>) -> Context {
    gpu_with(texel_reads, None)
}

/// A validated context with the arrays' reads and the traversal's pass given (None: the
/// device's default).
pub fn gpu_with(texel_reads: Option<bool>, traversal_if_if: Option<bool>) -> Context {
    match Context::new(&GpuOptions {
        device: std::env::var("PATHREGEN_TEST_DEVICE").ok(),
        validation: Some(true),
        texel_reads,
        traversal_if_if,
        ..Default::default()
    }) {
        Ok(c) => c,
        Err(e) => {
            panic!("cannot open a Vulkan device with validation ({e}); run scripts/install-deps.sh")
        }
    }
}

pub fn assert_clean(ctx: &Context) {
    let messages = ctx.take_validation_messages();
    assert!(
        messages.is_empty(),
        "validation messages:\n{}",
        messages.join("\n")
    );
}

/// `../shared/<rel>` if present. When absent the test is skipped with a notice, unless
/// PATHREGEN_REQUIRE_SHARED=1 (CI), which makes it fail naming what is missing.
pub fn shared(rel: &str) -> Option<PathBuf> {
    let p = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../shared")
        .join(rel);
    if p.exists() {
        return Some(p);
    }
    if std::env::var("PATHREGEN_REQUIRE_SHARED").is_ok_and(|v| v == "1") {
        panic!(
            "missing {} (PATHREGEN_REQUIRE_SHARED=1): ../shared must sit beside the project",
            p.display()
        );
    }
    eprintln!("notice: skipping, {} is absent", p.display());
    None
}

/// Mean and standard error of the mean of independent estimates.
pub fn mean_and_error(xs: &[f64]) -> (f64, f64) {
    let n = xs.len() as f64;
    let mean = xs.iter().sum::<f64>() / n;
    let var = xs.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, (var / n).sqrt())
}

/// Mean of each channel over the pixels inside block (bx, by) of size `b`.
pub fn block_means(img: &pathregen::output::Image, b: u32) -> Vec<[f64; 3]> {
    let (nx, ny) = (img.width / b, img.height / b);
    let mut out = vec![[0.0; 3]; (nx * ny) as usize];
    for y in 0..ny * b {
        for x in 0..nx * b {
            let p = img.get(x, y);
            let o = &mut out[((y / b) * nx + x / b) as usize];
            for c in 0..3 {
                o[c] += p[c] as f64 / (b * b) as f64;
            }
        }
    }
    out
}

use glam::Vec3;
use pathregen::render::{Mode, RenderSettings};
use pathregen::scene::{Camera, Material, Scene, SceneTriangle};

/// Every integrator the generic tests (furnace, NaN, determinism, references) run on,
/// as pbrt-v4's integrators_test does: a name and its settings (other fields default).
pub fn integrators() -> Vec<(&'static str, RenderSettings)> {
    vec![
        (
            "NO",
            RenderSettings {
                mode: Mode::No,
                ..Default::default()
            },
        ),
        (
            "PR",
            RenderSettings {
                mode: Mode::Pr,
                ..Default::default()
            },
        ),
        (
            "PR (primary reuse)",
            RenderSettings {
                mode: Mode::Pr,
                reuse_primary: true,
                ..Default::default()
            },
        ),
        (
            "BDPT NO",
            RenderSettings {
                mode: Mode::BdptNo,
                ..Default::default()
            },
        ),
        (
            "BDPT",
            RenderSettings {
                mode: Mode::Bdpt,
                ..Default::default()
            },
        ),
        (
            "wavefront",
            RenderSettings {
                mode: Mode::Wavefront,
                ..Default::default()
            },
        ),
    ]
}

/// The integrators that render a scene lit by punctual lights or an environment
/// (BDPT starts its light subpaths on emissive triangles only, and says so).
#[allow(dead_code)]
pub fn integrators_for_all_emitters() -> Vec<(&'static str, RenderSettings)> {
    integrators()
        .into_iter()
        .filter(|(_, s)| !matches!(s.mode, Mode::Bdpt | Mode::BdptNo))
        .collect()
}

/// `base` with the mode and regeneration variant of an integrator from [`integrators`].
pub fn with_integrator(base: &RenderSettings, integrator: &RenderSettings) -> RenderSettings {
    RenderSettings {
        mode: integrator.mode,
        reuse_primary: integrator.reuse_primary,
        bdpt_debug: integrator.bdpt_debug,
        ..base.clone()
    }
}

/// The two triangles of the parallelogram o, o + u, o + u + v, o + v, facing u x v (flat
/// normals, white vertex colours).
#[allow(dead_code)]
pub fn parallelogram(o: Vec3, u: Vec3, v: Vec3, material: u32) -> [SceneTriangle; 2] {
    let n = u.cross(v).normalize();
    [[o, o + u, o + u + v], [o, o + u + v, o + v]].map(|positions| SceneTriangle {
        positions,
        normals: [n; 3],
        colors: [Vec3::ONE; 3],
        material,
    })
}

/// A closed cube [-1,1]^3 seen from inside: every face emits `le` and reflects with
/// albedo `rho` (one-sided, front faces pointing inwards). Radiance is Le / (1 - rho)
/// everywhere; cut at lm segments it is Le (1 - rho^lm) / (1 - rho).
pub fn furnace(rho: f32, le: f32) -> Scene {
    let m = Material {
        name: "furnace".into(),
        base_color: Vec3::splat(rho),
        emission: Vec3::splat(le),
        ..Material::diffuse("furnace", Vec3::splat(rho))
    };
    let mut tris = Vec::new();
    // Each face as (corner, edge u, edge v) with u x v pointing into the cube.
    let faces = [
        (Vec3::new(-1.0, -1.0, -1.0), Vec3::Z * 2.0, Vec3::X * 2.0), // floor, normal +y
        (Vec3::new(-1.0, 1.0, -1.0), Vec3::X * 2.0, Vec3::Z * 2.0),  // ceiling, -y
        (Vec3::new(-1.0, -1.0, -1.0), Vec3::X * 2.0, Vec3::Y * 2.0), // back, +z
        (Vec3::new(-1.0, -1.0, 1.0), Vec3::Y * 2.0, Vec3::X * 2.0),  // front, -z
        (Vec3::new(-1.0, -1.0, -1.0), Vec3::Y * 2.0, Vec3::Z * 2.0), // left, +x
        (Vec3::new(1.0, -1.0, -1.0), Vec3::Z * 2.0, Vec3::Y * 2.0),  // right, -x
    ];
    for (o, u, v) in faces {
        tris.extend(parallelogram(o, u, v, 0));
    }
    for t in &tris {
        assert!(
            t.geometric_normal()
                .dot(-(t.positions[0] + t.positions[1] + t.positions[2]))
                > 0.0,
            "furnace face must face inwards"
        );
    }
    let camera = Camera {
        position: Vec3::new(0.1, -0.2, 0.3),
        target: Vec3::new(0.5, 0.1, -1.0),
        up: Vec3::Y,
        yfov: 1.2,
        aperture_radius: 0.0,
        focus_distance: 1.0,
        projection: pathregen::scene::Projection::Perspective,
    };
    Scene::new("furnace", tris, vec![m], Some(camera))
}

/// Channel means of `k` independent renders (seeds 1..=k), each of `spp` passes: the
/// mean image and, per channel, the image mean and its standard error across renders.
pub fn render_batches(
    renderer: &pathregen::render::Renderer,
    settings: &pathregen::render::RenderSettings,
    camera: &Camera,
    spp: u32,
    k: u32,
) -> (
    pathregen::output::Image,
    [(f64, f64); 3],
    Vec<pathregen::output::Image>,
) {
    let mut images = Vec::new();
    for seed in 1..=k {
        let mut s = settings.clone();
        s.seed = seed;
        let (img, stats) = renderer.render(&s, camera, spp).expect("render");
        assert_eq!(stats.nonfinite_paths, 0, "non-finite paths");
        assert!(img.all_finite(), "NaN or Inf in the image");
        images.push(img);
    }
    let n = images[0].pixels.len();
    let mut mean = pathregen::output::Image::new(images[0].width, images[0].height);
    for i in 0..n {
        for c in 0..3 {
            mean.pixels[i][c] =
                (images.iter().map(|im| im.pixels[i][c] as f64).sum::<f64>() / k as f64) as f32;
        }
    }
    let per_channel = [0, 1, 2].map(|c| {
        let xs: Vec<f64> = images.iter().map(|im| im.mean()[c]).collect();
        mean_and_error(&xs)
    });
    (mean, per_channel, images)
}

/// What every lane schedule of the same samples traces alike: rays, paths and segments
/// (and non-finite paths), whichever lanes ran which jobs.
pub fn rays_and_paths(s: &pathregen::render::RenderStats) -> [u64; 6] {
    [
        s.camera_rays,
        s.extension_rays,
        s.shadow_rays,
        s.paths_completed,
        s.path_segments,
        s.nonfinite_paths,
    ]
}

/// Two renders of the same samples by other lane schedules (`what`): the same rays and
/// paths, and the same image to the bit, not a black one, since each sample's random
/// stream and result slot belong to its job, not its lane.
pub fn assert_same_samples(
    what: &str,
    (a, sa): (&pathregen::output::Image, &pathregen::render::RenderStats),
    (b, sb): (&pathregen::output::Image, &pathregen::render::RenderStats),
) {
    assert!(a.mean().iter().all(|&m| m > 0.0), "{what}: a black image");
    assert_eq!(
        rays_and_paths(sb),
        rays_and_paths(sa),
        "{what}: rays and paths"
    );
    assert!(
        a.pixels == b.pixels,
        "{what}: the images differ; each sample must be the same whichever lane ran it"
    );
}
