//! `pathregen compare IMAGE REFERENCE`: per-channel bias, RMSE, relative MSE and PSNR,
//! and optionally a false-colour difference image.

use anyhow::{bail, Result};
use clap::Args;
use pathregen::output::{check_writable, Comparison, Image, RELATIVE_MSE_EPSILON};
use std::path::{Path, PathBuf};

#[derive(Args, Debug, Clone)]
pub struct CompareArgs {
    /// The image to judge: .exr (linear) or .png (sRGB, decoded to linear).
    pub image: PathBuf,
    /// The reference, .exr or .png: the same size, or an integer multiple larger (then
    /// box-downsampled, exact for a box pixel filter).
    pub reference: PathBuf,
    /// Also write a false-colour difference image (PNG) of the channel means: white
    /// where equal, red where IMAGE is brighter, blue where darker.
    #[arg(long, value_name = "FILE")]
    pub diff: Option<PathBuf>,
}

fn read(path: &Path) -> Result<Image> {
    let img = Image::read(path)?;
    let bad = img
        .pixels
        .iter()
        .filter(|p| !p.iter().all(|c| c.is_finite()))
        .count();
    if bad > 0 {
        bail!(
            "{}: {bad} pixels are not finite (NaN or Inf): no statistic of it is defined",
            path.display()
        );
    }
    Ok(img)
}

pub fn run(a: CompareArgs) -> Result<i32> {
    if let Some(d) = &a.diff {
        let ext = d.extension().map(|e| e.to_string_lossy().to_lowercase());
        if ext.as_deref() != Some("png") {
            bail!(
                "--diff {}: the difference image is a PNG: its name must end in .png",
                d.display()
            );
        }
        check_writable(d)?;
        super::outputs::check_not_an_input("--diff", d, &[&a.image, &a.reference])?;
    }
    let img = read(&a.image)?;
    let reference = read(&a.reference)?;
    let Some(c) = img.compare(&reference) else {
        bail!(
            "{}: {}x{} does not match {}x{} of {} (nor divides it)",
            a.image.display(),
            img.width,
            img.height,
            reference.width,
            reference.height,
            a.reference.display()
        );
    };
    println!(
        "image {} ({}x{}), reference {} ({}x{}{})",
        a.image.display(),
        img.width,
        img.height,
        a.reference.display(),
        reference.width,
        reference.height,
        if c.downsampled > 1 {
            format!(", box-downsampled {}x", c.downsampled)
        } else {
            String::new()
        }
    );
    print!("{}", table(&c));
    if let Some(d) = &a.diff {
        if let Some((diff, scale)) = img.difference_image(&reference) {
            diff.write_png(d, 0.0)?;
            eprintln!("wrote {}", d.display());
            println!(
                "difference image: full red (brighter) or blue (darker) at |difference| >= \
                 {scale:.5} (99th percentile)"
            );
        }
    }
    Ok(0)
}

/// The statistics as aligned rows, with notes for what is undefined.
/// A statistic in a 14-character cell (five decimals, or exponent form when huge),
/// with its sign where `signed`.
fn cell(v: f64, signed: bool) -> String {
    let sign = if signed && v >= 0.0 { "+" } else { "" };
    format!("{sign}{}", super::fixed(v, 5))
}

fn table(c: &Comparison) -> String {
    let mut out = String::new();
    let mut row = |name: &str, cells: [String; 3]| {
        out.push_str(&format!(
            "{name:<16}{:>14}{:>14}{:>14}\n",
            cells[0], cells[1], cells[2]
        ));
    };
    let each = |f: &dyn Fn(usize) -> String| [0, 1, 2].map(f);
    row("channel", ["R".into(), "G".into(), "B".into()]);
    row("mean", each(&|i| cell(c.mean[i], false)));
    row(
        "reference mean",
        each(&|i| cell(c.reference_mean[i], false)),
    );
    row("bias", each(&|i| cell(c.bias[i], true)));
    row(
        "relative bias",
        each(&|i| match c.relative_bias[i] {
            Some(r) => format!("{:+.3}%", r * 100.0),
            None => "undefined".into(),
        }),
    );
    row("rmse", each(&|i| cell(c.rmse_channels[i], false)));
    row("relative mse", each(&|i| cell(c.relative_mse[i], false)));
    row(
        "psnr (dB)",
        each(&|i| match c.psnr[i] {
            Some(p) if p.is_infinite() => "inf".into(),
            Some(p) => format!("{p:.2}"),
            None => "undefined".into(),
        }),
    );
    out.push_str(&format!("rmse (all)      {}\n", cell(c.rmse, false)));
    let zero: Vec<&str> = ["R", "G", "B"]
        .iter()
        .zip(c.reference_mean)
        .filter(|(_, m)| *m == 0.0)
        .map(|(n, _)| *n)
        .collect();
    if !zero.is_empty() {
        out.push_str(&format!(
            "note: reference mean is 0 in {}: relative bias undefined\n",
            zero.join(", ")
        ));
    }
    if c.peak > 0.0 {
        out.push_str(&format!(
            "note: psnr peak = the reference's largest value, {:.5}; relative mse = mean of \
             (a - b)^2 / (b^2 + {RELATIVE_MSE_EPSILON})\n",
            c.peak
        ));
    } else {
        out.push_str("note: the reference is black: psnr undefined\n");
    }
    if c.psnr.iter().any(|p| p.is_some_and(f64::is_infinite)) {
        out.push_str("note: psnr inf: the images agree exactly there\n");
    }
    out
}
