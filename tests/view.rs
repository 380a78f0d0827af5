//! `pathregen view` under Xvfb on lavapipe: the scripted mode's screenshot is the
//! offline render of the same camera, size, samples and seed, and a machine without a
//! display gets a clear message and exit 1.

mod common;

use common::cli::{assert_fails, assert_ok, bin, tmp};
use pathregen::output::Image;
use std::path::Path;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// An Xvfb server on a free display, killed on drop.
struct Xvfb {
    child: Child,
    display: String,
}

impl Drop for Xvfb {
    fn drop(&mut self) {
        // SIGTERM lets Xvfb remove its socket and lock file; SIGKILL only if it hangs.
        let pid = self.child.id().to_string();
        let _ = Command::new("kill").args(["-TERM", &pid]).status();
        for _ in 0..100 {
            if let Ok(Some(_)) = self.child.try_wait() {
                return;
            }
            std::thread::sleep(Duration::from_millis(20));
        }
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

fn display_taken(n: u32) -> bool {
    Path::new(&format!("/tmp/.X11-unix/X{n}")).exists()
        || Path::new(&format!("/tmp/.X{n}-lock")).exists()
}

/// Starts Xvfb on a display it picks itself (`-displayfd 1`: it writes the number it
/// got to its stdout), so parallel tests and other users' servers never collide. When
/// Xvfb is missing or does not come up the test is skipped with a notice, unless
/// PATHREGEN_REQUIRE_SHARED=1 (CI, which installs xvfb via scripts/install-deps.sh):
/// then it fails saying so.
fn xvfb() -> Option<Xvfb> {
    let why = match start_xvfb() {
        Ok(x) => return Some(x),
        Err(why) => why,
    };
    unavailable(&format!("cannot start Xvfb: {why}"));
    None
}

/// Skips the test with a notice, or fails it under PATHREGEN_REQUIRE_SHARED=1.
fn unavailable(why: &str) {
    if std::env::var("PATHREGEN_REQUIRE_SHARED").is_ok_and(|v| v == "1") {
        panic!("{why} (PATHREGEN_REQUIRE_SHARED=1; scripts/install-deps.sh installs it)");
    }
    eprintln!("notice: skipping, {why}");
}

fn start_xvfb() -> Result<Xvfb, String> {
    // -noreset: by default an X server resets when its last client disconnects, and a
    // client connecting during the reset is refused. The socket probe below and every
    // xdotool poll are such last clients, racing the viewer's own connection (30 of
    // 300 connections failed that way here without it, 0 with it).
    let mut child = Command::new("Xvfb")
        .args([
            "-noreset",
            "-displayfd",
            "1",
            "-screen",
            "0",
            "320x240x24",
            "-nolisten",
            "tcp",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn()
        .map_err(|e| format!("cannot run Xvfb ({e}); install it: apt-get install xvfb"))?;
    let stdout = child.stdout.take().ok_or("no stdout")?;
    let (tx, rx) = std::sync::mpsc::channel();
    std::thread::spawn(move || {
        let mut line = String::new();
        let _ = std::io::BufRead::read_line(&mut std::io::BufReader::new(stdout), &mut line);
        let _ = tx.send(line);
    });
    let line = rx.recv_timeout(Duration::from_secs(30));
    let number = line.as_deref().map(str::trim).unwrap_or("");
    if number.is_empty() || number.parse::<u32>().is_err() {
        let _ = child.kill();
        let status = child.wait().map(|s| s.to_string()).unwrap_or_default();
        return Err(format!(
            "Xvfb -displayfd gave no display number within 30 s ({status})"
        ));
    }
    // The number can come before the server listens: wait until its socket accepts.
    let socket = format!("/tmp/.X11-unix/X{number}");
    let deadline = std::time::Instant::now() + Duration::from_secs(20);
    while std::os::unix::net::UnixStream::connect(&socket).is_err() {
        if std::time::Instant::now() > deadline {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!(
                "Xvfb :{number} does not accept connections on {socket}"
            ));
        }
        std::thread::sleep(Duration::from_millis(20));
    }
    Ok(Xvfb {
        child,
        display: format!(":{number}"),
    })
}

fn view(x: &Xvfb, dir: &Path, args: &[&str]) -> std::process::Output {
    bin()
        .current_dir(dir)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .arg("view")
        .args(args)
        .output()
        .unwrap()
}

#[test]
fn the_scripted_screenshot_is_the_offline_render_pixel_for_pixel() {
    let Some(x) = xvfb() else { return };
    let dir = tmp("view-screenshot");
    // (view flags, render flags): N frames of k spp against one render of N*k spp.
    let cases: [(&[&str], &[&str]); 2] = [
        (&["--frames", "4"], &["--spp", "4"]),
        (
            &[
                "--frames",
                "3",
                "--spp-per-frame",
                "2",
                "--mode",
                "no",
                "--seed",
                "7",
            ],
            &["--spp", "6", "--mode", "no", "--seed", "7"],
        ),
    ];
    for (i, (view_flags, render_flags)) in cases.iter().enumerate() {
        let shot = format!("shot{i}.exr");
        let reference = format!("ref{i}.exr");
        let mut args = view_flags.to_vec();
        args.extend([
            "--screenshot",
            &shot,
            "--exit",
            "--width",
            "64",
            "--height",
            "64",
        ]);
        let out = view(&x, &dir, &args);
        let err = assert_ok(&out, &format!("view {args:?}"));
        assert!(err.contains(&format!("wrote {shot}")), "{err}");
        let mut args = render_flags.to_vec();
        args.extend([
            "--width", "64", "--height", "64", "--no-png", "-o", &reference,
        ]);
        let out = common::cli::run_in(&dir, &[&["render"], &args[..]].concat());
        assert_ok(&out, &format!("render {args:?}"));

        let a = Image::read(&dir.join(&shot)).unwrap();
        let b = Image::read(&dir.join(&reference)).unwrap();
        assert_eq!(
            (a.width, a.height),
            (64, 64),
            "the screenshot has the window's size"
        );
        assert!(
            a.mean().iter().all(|&m| m > 0.01),
            "a lit image: {:?}",
            a.mean()
        );
        // Samples are seeded by pixel, sample index and seed alone and the film sums
        // in f64, so passes of any size give the same mean: the strongest true
        // statement is equality, pixel for pixel.
        let differing = a
            .pixels
            .iter()
            .zip(&b.pixels)
            .filter(|(p, q)| p != q)
            .count();
        assert_eq!(
            differing,
            0,
            "case {i}: {differing} of 4096 pixels differ from the render (means {:?} vs {:?})",
            a.mean(),
            b.mean()
        );
    }
}

#[test]
fn a_png_screenshot_is_the_srgb_encoding_of_the_displayed_image() {
    let Some(x) = xvfb() else { return };
    let dir = tmp("view-png");
    let args = [
        "--frames",
        "2",
        "--screenshot",
        "shot.png",
        "--exit",
        "--width",
        "48",
        "--height",
        "32",
    ];
    assert_ok(&view(&x, &dir, &args), "view png");
    let out = common::cli::run_in(
        &dir,
        &[
            "render", "--spp", "2", "--width", "48", "--height", "32", "-o", "ref.exr",
        ],
    );
    assert_ok(&out, "render");
    let shot = std::fs::read(dir.join("shot.png")).unwrap();
    let reference = std::fs::read(dir.join("ref.png")).unwrap();
    let decode = |bytes: &[u8]| image::load_from_memory(bytes).unwrap().to_rgb8();
    assert_eq!(decode(&shot), decode(&reference), "PNG pixels differ");

    // `--exposure auto` picks the same stops for the same image in both.
    let auto = [
        "--frames",
        "2",
        "--screenshot",
        "auto.png",
        "--exit",
        "--width",
        "48",
        "--height",
        "32",
        "--exposure",
        "auto",
    ];
    assert_ok(&view(&x, &dir, &auto), "view --exposure auto");
    let out = common::cli::run_in(
        &dir,
        &[
            "render",
            "--spp",
            "2",
            "--width",
            "48",
            "--height",
            "32",
            "--exposure",
            "auto",
            "-o",
            "ref-auto.exr",
        ],
    );
    assert_ok(&out, "render --exposure auto");
    let shot = decode(&std::fs::read(dir.join("auto.png")).unwrap());
    assert_eq!(
        shot,
        decode(&std::fs::read(dir.join("ref-auto.png")).unwrap())
    );
    assert_ne!(shot, decode(&reference), "auto is not exposure 0 here");
}

/// A screenshot's format follows its extension, as render's -o does: a name that is
/// neither .exr nor .png is refused before anything runs, display or not.
#[test]
fn a_screenshot_named_other_than_exr_or_png_is_refused() {
    let dir = tmp("view-screenshot-name");
    for name in ["shot.jpg", "shot"] {
        let out = bin()
            .current_dir(&dir)
            .env_remove("DISPLAY")
            .env_remove("WAYLAND_DISPLAY")
            .args(["view", "--frames", "1", "--exit", "--screenshot", name])
            .output()
            .unwrap();
        let err = assert_fails(
            &out,
            name,
            &format!("--screenshot {name}: the name must end in .exr"),
        );
        assert!(!err.contains("no display:"), "{err}");
    }
    assert_eq!(
        std::fs::read_dir(&dir).unwrap().count(),
        0,
        "nothing written"
    );
}

#[test]
fn without_a_display_view_exits_1_with_a_clear_message() {
    let dir = tmp("view-no-display");
    let out = bin()
        .current_dir(&dir)
        .env_remove("DISPLAY")
        .env_remove("WAYLAND_DISPLAY")
        .args(["view", "--frames", "1", "--exit"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = assert_fails(&out, "view without DISPLAY", "no display:");
    assert!(
        err.contains("use `pathregen render`, or run under Xvfb"),
        "{err}"
    );

    // A DISPLAY that names no server: winit cannot connect, same message.
    let n = (400..600).find(|&n| !display_taken(n)).unwrap();
    let out = bin()
        .current_dir(&dir)
        .env("DISPLAY", format!(":{n}"))
        .env_remove("WAYLAND_DISPLAY")
        .args(["view", "--frames", "1", "--exit"])
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1), "{}", common::cli::stderr(&out));
    let err = assert_fails(&out, "view with a dead DISPLAY", "no display:");
    assert!(err.contains("run under Xvfb"), "{err}");
}

/// Pixels of `a` that differ from the offline render `render --spp spp` at a's size.
fn differing_from_render(dir: &Path, shot: &str, spp: u32) -> (Image, usize) {
    let a = Image::read(&dir.join(shot)).unwrap();
    let reference = format!("{shot}-ref.exr");
    let (w, h, spp) = (a.width.to_string(), a.height.to_string(), spp.to_string());
    let args = [
        "render", "--spp", &spp, "--width", &w, "--height", &h, "--no-png", "-o", &reference,
    ];
    assert_ok(&common::cli::run_in(dir, &args), "render");
    let b = Image::read(&dir.join(&reference)).unwrap();
    let n = a
        .pixels
        .iter()
        .zip(&b.pixels)
        .filter(|(p, q)| p != q)
        .count();
    (a, n)
}

#[test]
fn resizing_and_minimizing_restart_accumulation_at_the_new_size() {
    let Some(x) = xvfb() else { return };
    let dir = tmp("view-resize");
    // After 2 frames the window becomes 40x24: the swapchain is rebuilt and the
    // script's 3 frames start over at that size. A 0x0 size (as winit reports a
    // minimize) drops swapchain and session until the size comes back.
    for (shot, resize, size) in [
        ("resized.exr", "2:40x24", (40, 24)),
        ("minimized.exr", "1:0x0", (64, 64)),
    ] {
        let args = [
            "--frames",
            "3",
            "--screenshot",
            shot,
            "--exit",
            "--width",
            "64",
            "--height",
            "64",
            "--debug-resize",
            resize,
        ];
        assert_ok(&view(&x, &dir, &args), &format!("view {args:?}"));
        let (a, differing) = differing_from_render(&dir, shot, 3);
        assert_eq!((a.width, a.height), size, "{shot}");
        assert_eq!(
            differing, 0,
            "{shot}: pixels differ from the render at its size"
        );
    }
}

/// Runs xdotool against display `x`; its stdout, trimmed.
fn xdotool(x: &Xvfb, args: &[&str]) -> Option<String> {
    let out = Command::new("xdotool")
        .env("DISPLAY", &x.display)
        .args(args)
        .stderr(Stdio::null())
        .output()
        .ok()?;
    out.status
        .success()
        .then(|| String::from_utf8_lossy(&out.stdout).trim().to_string())
}

/// Polls `f` every 50 ms for up to 120 s: a guard against hangs only, as each key may
/// build new kernels under validation layers on a loaded machine.
fn within<T>(what: &str, mut f: impl FnMut() -> Option<T>) -> T {
    let deadline = std::time::Instant::now() + Duration::from_secs(120);
    loop {
        if let Some(v) = f() {
            return v;
        }
        assert!(
            std::time::Instant::now() < deadline,
            "timed out waiting for {what}"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
}

#[test]
fn keys_cycle_the_integrator_scale_c_save_and_quit() {
    let Some(x) = xvfb() else { return };
    if Command::new("xdotool").arg("version").output().is_err() {
        return unavailable("xdotool is missing: apt-get install xdotool");
    }
    let dir = tmp("view-keys");
    let log = std::fs::File::create(dir.join("stderr.txt")).unwrap();
    let child = bin()
        .current_dir(&dir)
        .env("DISPLAY", &x.display)
        .env_remove("WAYLAND_DISPLAY")
        .args(["view", "--width", "64", "--height", "48"])
        .stderr(log)
        .spawn()
        .unwrap();
    // Killed on drop, should an assertion fail first.
    struct Viewer(Child);
    impl Drop for Viewer {
        fn drop(&mut self) {
            let _ = self.0.kill();
            let _ = self.0.wait();
        }
    }
    let mut child = Viewer(child);
    let stderr = || std::fs::read_to_string(dir.join("stderr.txt")).unwrap_or_default();
    let window = within("the window", || {
        if let Ok(Some(status)) = child.0.try_wait() {
            panic!("the viewer exited ({status}): {}", stderr());
        }
        let ids = xdotool(&x, &["search", "--name", "pathregen view"])?;
        ids.lines().next().map(str::to_string)
    });
    xdotool(&x, &["windowfocus", &window]);
    let title = |needle: &str| {
        within(&format!("a title with '{needle}'"), || {
            xdotool(&x, &["getwindowname", &window]).filter(|t| t.contains(needle))
        })
    };
    let t = title(" spp | ");
    assert!(
        t.contains("| PR c 0.001 |") && t.contains("filter: off"),
        "{t}"
    );
    assert!(t.contains("Mrays/s") && t.contains(" ms"), "{t}");
    // Keys go through XTEST to the focused window, as a user's would.
    xdotool(&x, &["key", "m"]);
    title("| PR reuse-primary c 0.001 |");
    xdotool(&x, &["key", "m"]);
    title("| wavefront c 0.001 |");
    xdotool(&x, &["key", "m"]);
    title("| BDPT NO c 0.001 |");
    xdotool(&x, &["key", "m"]);
    title("| BDPT c 0.001 |");
    xdotool(&x, &["key", "m"]);
    title("| NO c 0.001 |");
    xdotool(&x, &["key", "m"]);
    title("| PR c 0.001 |");
    xdotool(&x, &["key", "plus"]);
    title("| PR c 0.01 |");
    xdotool(&x, &["key", "minus", "minus"]);
    title("| PR c 0.0001 |");
    // F filters the displayed image (the guides traced for this camera) and back.
    xdotool(&x, &["key", "f"]);
    title("filter: on");
    xdotool(&x, &["key", "f"]);
    title("filter: off");
    xdotool(&x, &["key", "w", "p"]);
    within("view-0000.png", || {
        dir.join("view-0000.png").exists().then_some(())
    });
    xdotool(&x, &["key", "Escape"]);
    let status = within("the viewer to quit on Escape", || {
        child.0.try_wait().ok().flatten()
    });
    let err = stderr();
    assert!(status.success(), "{err}");
    assert!(
        !err.contains("[ERROR") && !err.contains("[WARNING"),
        "{err}"
    );
    assert!(
        err.contains("wrote view-0000.exr") && err.contains("wrote view-0000.png"),
        "{err}"
    );
    let saved = Image::read(&dir.join("view-0000.exr")).unwrap();
    assert_eq!((saved.width, saved.height), (64, 48));
}
