//! Compiles every kernel under glsl/ to SPIR-V with shaderc.
//!
//! The source's extension names its stage, as glslang's does: `.comp` compute, `.rgen`
//! / `.rmiss` / `.rchit` ray generation, miss and closest hit (the driver-rt peer).
//!
//! `#include "x"` resolves relative to the including file; errors read
//! `glsl/file.comp:LINE: message`; every kernel is compiled before the build fails so all
//! errors show at once; cargo re-runs this when any included file changes.

use std::cell::RefCell;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::rc::Rc;

#[allow(dead_code)]
mod shared {
    include!("src/render/shared.rs");
}

fn main() {
    let manifest =
        PathBuf::from(std::env::var("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let out_dir = PathBuf::from(std::env::var("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=src/render/shared.rs");
    println!("cargo:rerun-if-changed=glsl");
    // Kernel A/B experiments (scripts/gpu/): extra `NAME=VALUE` defines, comma-separated,
    // e.g. PATHREGEN_GLSL_DEFINES=BVH_SHARED_STACK=8 for one binary of a comparison.
    println!("cargo:rerun-if-env-changed=PATHREGEN_GLSL_DEFINES");
    let experiment = std::env::var("PATHREGEN_GLSL_DEFINES").unwrap_or_default();
    let experiment: Vec<(String, String)> = experiment
        .split(',')
        .filter(|d| !d.trim().is_empty())
        .map(|d| match d.split_once('=') {
            Some((k, v)) => (k.trim().to_string(), v.trim().to_string()),
            None => (d.trim().to_string(), "1".to_string()),
        })
        .collect();

    let compiler = match shaderc::Compiler::new() {
        Ok(c) => c,
        Err(e) => panic!("shaderc could not start ({e}); run scripts/install-deps.sh"),
    };
    let mut errors = Vec::new();
    // Every kernel, and the texel-read variant of each scene kernel.
    let mut kernels: Vec<(String, &str, Vec<&str>)> = Vec::new();
    for &(name, source, defines) in shared::KERNEL_SOURCES {
        kernels.push((name.to_string(), source, defines.to_vec()));
        if shared::TEXEL_READ_KERNELS.contains(&name) {
            let mut texel = defines.to_vec();
            texel.push(shared::TEXEL_READS_DEFINE);
            kernels.push((format!("{name}_texel"), source, texel));
        }
    }
    for (name, source, defines) in &kernels {
        let rel = format!("glsl/{source}");
        let path = manifest.join(&rel);
        let Some(kind) = shader_kind(source) else {
            errors.push(format!(
                "{rel}: unknown shader stage (expected .comp, .rgen, .rmiss or .rchit)"
            ));
            continue;
        };
        println!("cargo:rerun-if-changed={rel}");
        let text = match std::fs::read_to_string(&path) {
            Ok(t) => t,
            Err(e) => {
                errors.push(format!("{rel}: cannot read: {e}"));
                continue;
            }
        };
        let included = Rc::new(RefCell::new(BTreeSet::new()));
        let mut options = shaderc::CompileOptions::new().expect("shaderc options");
        options.set_target_env(
            shaderc::TargetEnv::Vulkan,
            shaderc::EnvVersion::Vulkan1_2 as u32,
        );
        options.set_target_spirv(shaderc::SpirvVersion::V1_5);
        options.set_optimization_level(shaderc::OptimizationLevel::Performance);
        options.set_generate_debug_info();
        for (k, v) in shared::GLSL_DEFINES {
            options.add_macro_definition(k, Some(&v.to_string()));
        }
        for d in defines {
            options.add_macro_definition(d, Some("1"));
        }
        for (k, v) in &experiment {
            options.add_macro_definition(k, Some(v));
        }
        let root = manifest.clone();
        let seen = included.clone();
        options.set_include_callback(move |requested, _kind, requester, _depth| {
            let base = Path::new(requester).parent().unwrap_or(Path::new("glsl"));
            let rel = normalize(&base.join(requested));
            let full = root.join(&rel);
            let content = std::fs::read_to_string(&full)
                .map_err(|e| format!("cannot include \"{requested}\" ({}): {e}", rel.display()))?;
            seen.borrow_mut().insert(rel.display().to_string());
            Ok(shaderc::ResolvedInclude {
                resolved_name: rel.display().to_string(),
                content,
            })
        });
        let result = compiler.compile_into_spirv(&text, kind, &rel, "main", Some(&options));
        for f in included.borrow().iter() {
            println!("cargo:rerun-if-changed={f}");
        }
        match result {
            Ok(artifact) => {
                if artifact.get_num_warnings() > 0 {
                    for line in artifact.get_warning_messages().lines() {
                        println!("cargo:warning={line}");
                    }
                }
                let out = out_dir.join(format!("{name}.spv"));
                std::fs::write(&out, artifact.as_binary_u8()).expect("write SPIR-V to OUT_DIR");
            }
            Err(e) => errors.push(format_error(&e.to_string())),
        }
    }
    if !errors.is_empty() {
        for e in &errors {
            for line in e.lines() {
                eprintln!("{line}");
            }
        }
        panic!(
            "{} kernel(s) failed to compile:\n{}",
            errors.len(),
            errors.join("\n")
        );
    }
}

/// The stage of a GLSL source, from its extension (glslang's convention).
fn shader_kind(source: &str) -> Option<shaderc::ShaderKind> {
    match Path::new(source).extension()?.to_str()? {
        "comp" => Some(shaderc::ShaderKind::Compute),
        "rgen" => Some(shaderc::ShaderKind::RayGeneration),
        "rmiss" => Some(shaderc::ShaderKind::Miss),
        "rchit" => Some(shaderc::ShaderKind::ClosestHit),
        _ => None,
    }
}

/// shaderc prints `file:LINE: error: ...`; keep that shape and drop the counts footer.
fn format_error(message: &str) -> String {
    message
        .lines()
        .filter(|l| {
            !l.trim().is_empty()
                && !l.contains("error(s) generated")
                && !l.starts_with("compilation error")
        })
        .map(|l| l.replacen(": error: ", ": ", 1))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Lexically normalizes `a/b/../c` to `a/c` so include names stay short and stable.
fn normalize(p: &Path) -> PathBuf {
    let mut out = PathBuf::new();
    for c in p.components() {
        match c {
            std::path::Component::ParentDir => {
                out.pop();
            }
            std::path::Component::CurDir => {}
            other => out.push(other.as_os_str()),
        }
    }
    out
}
