//! Which files a render writes, decided from `-o`, `--png` and `--no-png` before any work
//! starts, and writing them: one "wrote PATH" line per file, each file whole or absent
//! (the library writes through a temporary file and a rename).
//!
//! Rules:
//! - the output's extension decides its format: `.exr` is linear OpenEXR, `.png` an sRGB
//!   PNG and nothing else; any other extension is an error;
//! - an EXR output gets an sRGB PNG preview beside it (`NAME.png`) unless `--no-png`;
//!   `--png FILE` puts the preview at FILE (which must end in .png), `--png` alone is
//!   the default place;
//! - an AOV goes to `NAME.aov-KIND.exr` (and `.png`), NAME the output's stem, so it never
//!   takes the beauty image's name;
//! - snapshots are `NAME-<passes>spp.exr` (and `.png`).

use anyhow::{bail, Result};
use pathregen::output::{check_writable, Image};
use std::path::{Path, PathBuf};

/// The files of one render.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Outputs {
    /// Linear RGB OpenEXR.
    pub exr: Option<PathBuf>,
    /// sRGB PNG: the output itself, or the preview beside the EXR.
    pub png: Option<PathBuf>,
    /// Whether `png` was named with `--png FILE` (kept as is for AOVs).
    png_named: bool,
}

pub(super) fn extension(path: &Path) -> Option<String> {
    path.extension().map(|e| e.to_string_lossy().to_lowercase())
}

/// Refuses an output (`flag` PATH) that is one of the command's inputs: writing it would
/// destroy what was read. Paths are compared as the files they name where they exist.
pub(super) fn check_not_an_input(flag: &str, output: &Path, inputs: &[&Path]) -> Result<()> {
    let same = |a: &Path, b: &Path| match (a.canonicalize(), b.canonicalize()) {
        (Ok(a), Ok(b)) => a == b,
        _ => a == b,
    };
    if let Some(input) = inputs.iter().find(|i| same(output, i)) {
        bail!(
            "{flag} {}: is the input {}, which writing it would destroy: give another name",
            output.display(),
            input.display()
        );
    }
    Ok(())
}

impl Outputs {
    /// Applies the rules above to `-o OUTPUT`, `--png [FILE]` (`None`: absent,
    /// `Some(None)`: without FILE) and `--no-png`.
    pub fn decide(output: &Path, png: Option<Option<PathBuf>>, no_png: bool) -> Result<Self> {
        if no_png && png.is_some() {
            bail!("--no-png and --png contradict each other: give one of them");
        }
        if let Some(Some(p)) = &png {
            if extension(p).as_deref() != Some("png") {
                bail!(
                    "--png {}: a PNG's name must end in .png (the format follows the extension)",
                    p.display()
                );
            }
        }
        match extension(output).as_deref() {
            Some("exr") => {
                let (png, png_named) = match png {
                    _ if no_png => (None, false),
                    Some(Some(p)) => (Some(p), true),
                    _ => (Some(output.with_extension("png")), false),
                };
                Ok(Self {
                    exr: Some(output.to_path_buf()),
                    png,
                    png_named,
                })
            }
            Some("png") => {
                if no_png {
                    bail!(
                        "-o {} writes a PNG only, so --no-png leaves nothing to write",
                        output.display()
                    );
                }
                if png.is_some() {
                    bail!(
                        "--png: the output {} is already a PNG (use -o NAME.exr --png FILE for \
                         an EXR with a PNG beside it)",
                        output.display()
                    );
                }
                Ok(Self {
                    exr: None,
                    png: Some(output.to_path_buf()),
                    png_named: false,
                })
            }
            other => bail!(
                "-o {}: {} extension: use .exr (linear OpenEXR, with an sRGB PNG beside it \
                 unless --no-png) or .png (sRGB PNG only)",
                output.display(),
                match other {
                    Some(e) => format!("unknown '.{e}'"),
                    None => "no".to_string(),
                }
            ),
        }
    }

    /// The files of AOV `kind` (`NAME.aov-KIND.exr` and `.png`); a PNG named with
    /// `--png FILE` stays FILE.
    pub fn for_aov(&self, kind: &str) -> Self {
        let tag = |p: &PathBuf| with_stem_suffix(p, &format!(".aov-{kind}"));
        Self {
            exr: self.exr.as_ref().map(tag),
            png: match &self.png {
                Some(p) if self.png_named => Some(p.clone()),
                p => p.as_ref().map(tag),
            },
            png_named: self.png_named,
        }
    }

    /// The files of a snapshot: `NAME-TAG.exr` and `.png`.
    pub fn tagged(&self, tag: &str) -> Self {
        let tag = |p: &PathBuf| with_stem_suffix(p, &format!("-{tag}"));
        Self {
            exr: self.exr.as_ref().map(tag),
            png: self.png.as_ref().map(tag),
            png_named: self.png_named,
        }
    }

    /// Checks that every file can be written, before the render starts.
    pub fn check_writable(&self) -> Result<()> {
        for p in self.exr.iter().chain(&self.png) {
            check_writable(p)?;
        }
        Ok(())
    }

    /// Writes `linear` as the EXR and `display` (times 2^exposure) as the PNG, each whole
    /// or not at all, and says "wrote PATH" once for each.
    pub fn write(&self, linear: &Image, display: &Image, exposure: f32) -> Result<()> {
        self.write_with(linear, display, exposure, &[])
    }

    /// [`Self::write`] with text attributes in the EXR header.
    pub fn write_with(
        &self,
        linear: &Image,
        display: &Image,
        exposure: f32,
        metadata: &[(String, String)],
    ) -> Result<()> {
        if let Some(p) = &self.exr {
            linear.write_exr_with_metadata(p, metadata)?;
            eprintln!("wrote {}", p.display());
        }
        if let Some(p) = &self.png {
            display.write_png(p, exposure)?;
            eprintln!("wrote {}", p.display());
        }
        Ok(())
    }
}

/// `dir/out.exr` + `-16spp` -> `dir/out-16spp.exr`.
pub(super) fn with_stem_suffix(path: &Path, suffix: &str) -> PathBuf {
    let stem = path
        .file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default();
    let ext = path
        .extension()
        .map(|e| format!(".{}", e.to_string_lossy()))
        .unwrap_or_default();
    path.with_file_name(format!("{stem}{suffix}{ext}"))
}

#[cfg(test)]
mod tests {
    use super::*;

    fn p(s: &str) -> PathBuf {
        PathBuf::from(s)
    }

    #[test]
    fn the_extension_decides_the_format() {
        let o = Outputs::decide(&p("d/x.exr"), None, false).unwrap();
        assert_eq!((o.exr, o.png), (Some(p("d/x.exr")), Some(p("d/x.png"))));
        let o = Outputs::decide(&p("x.PNG"), None, false).unwrap();
        assert_eq!((o.exr, o.png), (None, Some(p("x.PNG"))));
        assert!(Outputs::decide(&p("x.tiff"), None, false).is_err());
        assert!(Outputs::decide(&p("x"), None, false).is_err());
        assert!(Outputs::decide(&p("x.png"), None, true).is_err());
        assert!(Outputs::decide(&p("x.png"), Some(None), false).is_err());
    }

    #[test]
    fn png_flags() {
        let o = Outputs::decide(&p("x.exr"), Some(None), false).unwrap();
        assert_eq!(o.png, Some(p("x.png")));
        let o = Outputs::decide(&p("x.exr"), Some(Some(p("y.png"))), false).unwrap();
        assert_eq!(o.png, Some(p("y.png")));
        let o = Outputs::decide(&p("x.exr"), None, true).unwrap();
        assert_eq!(o.png, None);
        assert!(Outputs::decide(&p("x.exr"), Some(Some(p("y.exr"))), false).is_err());
        assert!(Outputs::decide(&p("x.exr"), Some(None), true).is_err());
    }

    #[test]
    fn aovs_and_snapshots_take_names_of_their_own() {
        let o = Outputs::decide(&p("d/box.exr"), None, false).unwrap();
        let a = o.for_aov("normal");
        assert_eq!(
            (a.exr, a.png),
            (
                Some(p("d/box.aov-normal.exr")),
                Some(p("d/box.aov-normal.png"))
            )
        );
        let named = Outputs::decide(&p("box.exr"), Some(Some(p("n.png"))), false).unwrap();
        assert_eq!(named.for_aov("depth").png, Some(p("n.png")));
        let s = o.tagged("16spp");
        assert_eq!(
            (s.exr, s.png),
            (Some(p("d/box-16spp.exr")), Some(p("d/box-16spp.png")))
        );
    }
}
