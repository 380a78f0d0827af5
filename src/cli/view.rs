//! `pathregen view`: the progressive render in a window (winit), with a fly camera.
//!
//! The event loop renders one pass per turn while the window is visible. A camera
//! move, a resize or a change of integrator or c starts a new session (the samples are
//! seeded by pixel and sample index, so a new session is all a move needs). A new
//! session's first pass is shown at once; after that the display updates at growing
//! intervals (0.1, 0.2, 0.4 ... s, capped at [`MAX_INTERVAL`]), so that waiting for
//! convergence spends its time on samples, not on downloads and presents.

use super::{load_scene, ModeArg, SceneArgs};
use anyhow::{bail, Context as _, Result};
use clap::Args;
use pathregen::gpu::{Context, GpuOptions, PresentOutcome, Presenter};
use pathregen::output::{Exposure, Image};
use pathregen::render::{Mode, RenderSettings, Renderer, Session};
use pathregen::scene::Camera;
use std::collections::HashSet;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::time::{Duration, Instant};
use winit::application::ApplicationHandler;
use winit::dpi::PhysicalSize;
use winit::event::{ElementState, MouseButton, WindowEvent};
use winit::event_loop::{ActiveEventLoop, ControlFlow, EventLoop};
use winit::keyboard::{Key, KeyCode, NamedKey, PhysicalKey};
use winit::raw_window_handle::HasDisplayHandle;
use winit::window::{Window, WindowId};

#[derive(Args, Debug)]
pub struct ViewArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Integrator at start (M cycles NO, PR, PR with --reuse-primary, BDPT NO, BDPT).
    #[arg(long, value_enum, default_value_t = ModeArg::Pr)]
    pub mode: ModeArg,
    /// Start with PR's primary-hit reuse.
    #[arg(long)]
    pub reuse_primary: bool,
    /// Fraction of paths accepted to be cut at lm (+/- multiply/divide it by 10).
    #[arg(long, default_value_t = pathregen::render::DEFAULT_C, allow_hyphen_values = true)]
    pub c: f64,
    /// Bounces of the regeneration phase (PR).
    #[arg(long, default_value_t = 100, allow_hyphen_values = true)]
    pub tr: u32,
    #[arg(long, default_value_t = 0)]
    pub seed: u32,
    /// Initial window width (the render follows the window's size).
    #[arg(long, default_value_t = 640, allow_hyphen_values = true)]
    pub width: u32,
    /// Initial window height.
    #[arg(long, default_value_t = 480, allow_hyphen_values = true)]
    pub height: u32,
    /// Samples per pixel added by each pass (each event-loop turn).
    #[arg(long, default_value_t = 1, allow_hyphen_values = true)]
    pub spp_per_frame: u32,
    /// Scripted: a fixed camera (input ignored), N presented frames of --spp-per-frame
    /// samples each, then --screenshot (and --exit).
    #[arg(long, allow_hyphen_values = true)]
    pub frames: Option<u32>,
    /// With --frames: the last displayed image, linear EXR if FILE ends .exr, an sRGB
    /// PNG if it ends .png (any other extension is an error).
    #[arg(long, value_name = "FILE", requires = "frames")]
    pub screenshot: Option<PathBuf>,
    /// With --frames: quit after them (exit 0).
    #[arg(long, requires = "frames")]
    pub exit: bool,
    /// Display exposure (the PNGs P and --screenshot write too): stops, or `auto`, chosen
    /// for each frame shown as `render --exposure auto` does.
    #[arg(long, default_value = "0", value_parser = super::parse_exposure, allow_negative_numbers = true)]
    pub exposure: Exposure,
    /// Test hook, "AFTER:WxH": after AFTER scripted frames ask the window for WxH
    /// (0x0: act as a minimize, restored 0.2 s later); the script then starts over.
    #[arg(long, hide = true, value_parser = parse_debug_resize, requires = "frames")]
    pub debug_resize: Option<(u32, u32, u32)>,
}

fn parse_debug_resize(s: &str) -> Result<(u32, u32, u32), String> {
    let bad = || format!("'{s}' is not AFTER:WxH");
    let (after, size) = s.split_once(':').ok_or_else(bad)?;
    let (w, h) = size.split_once('x').ok_or_else(bad)?;
    let n = |t: &str| t.trim().parse::<u32>().map_err(|_| bad());
    Ok((n(after)?, n(w)?, n(h)?))
}

/// F's post-process: the joint bilateral filter (`pathregen::render::Filter`) with its
/// default settings, its guides traced again whenever the camera or the size changes.
struct ViewFilter<'c> {
    filter: pathregen::render::Filter<'c>,
    settings: pathregen::render::FilterSettings,
    guides: Option<(Camera, u32, u32, pathregen::render::Guides)>,
}

impl ViewFilter<'_> {
    fn apply(
        &mut self,
        renderer: &Renderer,
        scene: &pathregen::scene::Scene,
        camera: &Camera,
        image: &Image,
    ) -> Result<Image> {
        let (w, h) = (image.width, image.height);
        let stale =
            !matches!(&self.guides, Some((c, gw, gh, _)) if c == camera && *gw == w && *gh == h);
        if stale {
            let g = pathregen::render::Guides::trace(renderer, scene, camera, w, h)?;
            self.guides = Some((*camera, w, h, g));
        }
        let Some((_, _, _, guides)) = &self.guides else {
            return Ok(image.clone());
        };
        Ok(self.filter.apply(image, guides, &self.settings)?.image)
    }
}

/// The largest window side: X11 takes sizes up to 32767, and GPUs' images up to 16384.
const MAX_WINDOW_SIDE: u32 = 16384;
/// The most samples per pixel one pass of the viewer adds.
const MAX_SPP_PER_FRAME: u32 = 1 << 16;

/// Longest wait between presents of a resting camera.
const MAX_INTERVAL: Duration = Duration::from_secs(10);
const FIRST_INTERVAL: Duration = Duration::from_millis(100);

pub fn run(a: ViewArgs) -> Result<i32> {
    if a.width == 0 || a.height == 0 {
        bail!(
            "--width/--height {}x{}: both must be at least 1",
            a.width,
            a.height
        );
    }
    if a.width > MAX_WINDOW_SIDE || a.height > MAX_WINDOW_SIDE {
        bail!(
            "--width/--height {}x{}: a window is at most {MAX_WINDOW_SIDE} pixels a side",
            a.width,
            a.height
        );
    }
    if a.spp_per_frame == 0 || a.spp_per_frame > MAX_SPP_PER_FRAME {
        bail!(
            "--spp-per-frame {}: from 1 to {MAX_SPP_PER_FRAME} samples per pass (a pass \
             must end for the window to answer)",
            a.spp_per_frame
        );
    }
    if a.frames == Some(0) {
        bail!("--frames 0: at least one frame is needed");
    }
    if a.tr == 0 && matches!(a.mode, ModeArg::Pr | ModeArg::Bdpt) {
        bail!("--tr 0: the regeneration phase needs at least one bounce");
    }
    pathregen::render::cut_depth(0.5, a.c).map_err(|e| anyhow::anyhow!("--c {}: {e}", a.c))?;
    if let Some(s) = &a.screenshot {
        if !matches!(super::outputs::extension(s).as_deref(), Some("exr" | "png")) {
            bail!(
                "--screenshot {}: the name must end in .exr (linear OpenEXR) or .png (sRGB PNG): \
                 the format follows the extension",
                s.display()
            );
        }
        pathregen::output::check_writable(s)?;
    }
    let set = |v: &str| std::env::var_os(v).is_some_and(|s| !s.is_empty());
    if !set("DISPLAY") && !set("WAYLAND_DISPLAY") {
        bail!(no_display("neither DISPLAY nor WAYLAND_DISPLAY is set"));
    }
    if !set("DISPLAY") {
        bail!(no_display(
            "WAYLAND_DISPLAY is set, but this build talks X11 only and DISPLAY is not set \
             (start XWayland)"
        ));
    }
    let event_loop = EventLoop::new()
        .map_err(|e| anyhow::anyhow!(no_display(&format!("cannot connect to it ({e})"))))?;
    let display = event_loop
        .display_handle()
        .map_err(|e| anyhow::anyhow!(no_display(&format!("no display handle ({e})"))))?
        .as_raw();

    let scene = load_scene(&a.scene)?;
    eprintln!("{}", scene.summary());
    let ctx = Context::with_display(
        &GpuOptions {
            device: a.scene.device.clone(),
            validation: None,
            ..Default::default()
        },
        display,
    )
    .context("cannot open a Vulkan device that can present to a window")?;
    eprintln!("device: {}", ctx.info());
    let renderer = Renderer::new(&ctx, &scene)?;
    let settings = RenderSettings {
        mode: a.mode.into(),
        width: a.width,
        height: a.height,
        c: a.c,
        tr: a.tr,
        seed: a.seed,
        reuse_primary: a.reuse_primary,
        ..Default::default()
    };
    let mut app = Viewer {
        ctx: &ctx,
        renderer: &renderer,
        settings,
        camera: scene.camera,
        speed: scene.extent() * 0.5,
        spp_per_frame: a.spp_per_frame,
        exposure: a.exposure,
        script: a.frames.map(|frames| Script {
            frames,
            presented: 0,
            screenshot: a.screenshot.clone(),
            exit: a.exit,
        }),
        scene: &scene,
        filter: Some(ViewFilter {
            filter: pathregen::render::Filter::new(&ctx),
            settings: Default::default(),
            guides: None,
        }),
        filter_on: false,
        debug_resize: a
            .debug_resize
            .map(|(after, w, h)| (after, PhysicalSize::new(w, h))),
        restore_at: None,
        awaiting: None,
        window: None,
        presenter: None,
        session: None,
        schedule: Schedule::new(Instant::now()),
        occluded: false,
        shown: None,
        held: HashSet::new(),
        drag: None,
        look: (0.0, 0.0),
        last_turn: Instant::now(),
        pass_ms: 0.0,
        last_title: Instant::now(),
        error: None,
        code: 0,
    };
    let run = event_loop.run_app(&mut app);
    let (error, code) = (app.error.take(), app.code);
    drop(app);
    let messages = ctx.take_validation_messages();
    for m in &messages {
        eprintln!("{m}");
    }
    run.context("the window's event loop failed")?;
    if let Some(e) = error {
        return Err(e);
    }
    Ok(code)
}

fn no_display(why: &str) -> String {
    format!(
        "no display: {why}; use `pathregen render`, or run under Xvfb \
         (xvfb-run -a pathregen view ...)"
    )
}

/// Presents of a session: its first pass at once, then at growing intervals
/// (0.1, 0.2, 0.4 ... s, at most [`MAX_INTERVAL`]) measured from each present.
#[derive(Clone, Copy, Debug)]
struct Schedule {
    next: Instant,
    interval: Duration,
}

impl Schedule {
    fn new(now: Instant) -> Self {
        Self {
            next: now,
            interval: FIRST_INTERVAL,
        }
    }

    fn due(&self, now: Instant) -> bool {
        now >= self.next
    }

    fn presented(&mut self, now: Instant) {
        self.next = now + self.interval;
        self.interval = (self.interval * 2).min(MAX_INTERVAL);
    }
}

struct Script {
    frames: u32,
    presented: u32,
    screenshot: Option<PathBuf>,
    exit: bool,
}

/// The last presented frame: the linear image behind it and its display bytes.
struct Shown {
    image: Image,
    /// The exposure it is shown at, in stops (`--exposure auto` picks it per image).
    stops: f32,
    rgba: Vec<u8>,
}

struct Viewer<'r, 'c> {
    ctx: &'c Context,
    renderer: &'r Renderer<'c>,
    settings: RenderSettings,
    camera: Camera,
    /// Fly speed, world units per second.
    speed: f32,
    spp_per_frame: u32,
    exposure: Exposure,
    script: Option<Script>,
    scene: &'r pathregen::scene::Scene,
    filter: Option<ViewFilter<'c>>,
    filter_on: bool,
    /// `--debug-resize`: after that many scripted frames, this size.
    debug_resize: Option<(u32, PhysicalSize<u32>)>,
    /// A simulated minimize ends then.
    restore_at: Option<Instant>,
    /// A requested size, waited for until the deadline.
    awaiting: Option<(PhysicalSize<u32>, Instant)>,
    window: Option<Arc<Window>>,
    presenter: Option<Presenter>,
    /// None while minimized or before the window exists.
    session: Option<Session<'r, 'c>>,
    /// When the resting camera's next frame is due.
    schedule: Schedule,
    /// Hidden behind other windows (where the platform says so): render nothing.
    occluded: bool,
    shown: Option<Shown>,
    held: HashSet<KeyCode>,
    /// Cursor position at the last drag event, while the left button is down.
    drag: Option<(f64, f64)>,
    /// Mouse-look pending since the last turn (pixels).
    look: (f64, f64),
    last_turn: Instant,
    pass_ms: f64,
    last_title: Instant,
    error: Option<anyhow::Error>,
    code: i32,
}

impl Viewer<'_, '_> {
    fn fail(&mut self, event_loop: &ActiveEventLoop, e: anyhow::Error) {
        if self.error.is_none() {
            self.error = Some(e);
        }
        self.code = 1;
        event_loop.exit();
    }

    fn scripted(&self) -> bool {
        self.script.as_ref().is_some_and(|s| s.presented < s.frames)
    }

    /// Starts accumulating anew at the swapchain's size (none while it is zero).
    fn restart(&mut self) -> Result<()> {
        self.session = None;
        let Some(p) = &self.presenter else {
            return Ok(());
        };
        let (w, h) = p.extent();
        if w == 0 || h == 0 {
            return Ok(());
        }
        self.settings.width = w;
        self.settings.height = h;
        self.session = Some(self.renderer.session(&self.settings, &self.camera)?);
        self.schedule = Schedule::new(Instant::now());
        if let Some(s) = &mut self.script {
            s.presented = 0;
        }
        Ok(())
    }

    fn resize(&mut self, size: PhysicalSize<u32>) -> Result<()> {
        if let Some(p) = &mut self.presenter {
            p.resize(size.width, size.height)?;
        }
        self.shown = None;
        self.restart()
    }

    /// Applies held keys and pending mouse-look; true if the camera moved.
    fn steer(&mut self, dt: f32) -> bool {
        if self.scripted() {
            self.look = (0.0, 0.0);
            return false;
        }
        let mut moved = false;
        if self.look != (0.0, 0.0) {
            let radians_per_pixel = 0.004;
            self.camera.look(
                -(self.look.0 * radians_per_pixel) as f32,
                -(self.look.1 * radians_per_pixel) as f32,
            );
            self.look = (0.0, 0.0);
            moved = true;
        }
        let axis = |plus: KeyCode, minus: KeyCode| {
            (self.held.contains(&plus) as i32 - self.held.contains(&minus) as i32) as f32
        };
        let (r, u, f) = (
            axis(KeyCode::KeyD, KeyCode::KeyA),
            axis(KeyCode::KeyE, KeyCode::KeyQ),
            axis(KeyCode::KeyW, KeyCode::KeyS),
        );
        if (r, u, f) != (0.0, 0.0, 0.0) {
            let shift = [KeyCode::ShiftLeft, KeyCode::ShiftRight];
            let fast = if shift.iter().any(|k| self.held.contains(k)) {
                4.0
            } else {
                1.0
            };
            let step = self.speed * fast * dt.min(0.25);
            self.camera.fly(r * step, u * step, f * step);
            moved = true;
        }
        moved
    }

    /// One turn of the loop: steer, render a pass, present when due.
    fn turn(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let now = Instant::now();
        if let Some(t) = self.restore_at {
            if now < t {
                event_loop.set_control_flow(ControlFlow::WaitUntil(t));
                return Ok(());
            }
            self.restore_at = None;
            if let Some(w) = &self.window {
                let size = w.inner_size();
                self.resize(size)?;
            }
        }
        if let Some((size, deadline)) = self.awaiting {
            let extent = self.presenter.as_ref().map(|p| p.extent());
            if extent == Some((size.width, size.height)) {
                self.awaiting = None;
            } else if now > deadline {
                bail!(
                    "--debug-resize: the window did not become {}x{} within 5 s",
                    size.width,
                    size.height
                );
            } else {
                let later = now + Duration::from_millis(10);
                event_loop.set_control_flow(ControlFlow::WaitUntil(later));
                return Ok(());
            }
        }
        let dt = (now - self.last_turn).as_secs_f32();
        self.last_turn = now;
        if self.steer(dt) {
            self.restart()?;
        }
        let session = match &mut self.session {
            Some(s) if !self.occluded => s,
            // Minimized or hidden: nothing to render until the window shows again.
            _ => {
                event_loop.set_control_flow(ControlFlow::Wait);
                return Ok(());
            }
        };
        event_loop.set_control_flow(ControlFlow::Poll);
        let started = Instant::now();
        let target = session
            .samples_per_pixel()
            .saturating_add(self.spp_per_frame);
        session.run_until(target)?;
        self.pass_ms = started.elapsed().as_secs_f64() * 1e3;
        let due = self.scripted() || self.schedule.due(Instant::now());
        if due {
            self.present_new(event_loop)?;
        } else if self.last_title.elapsed() > Duration::from_millis(250) {
            self.update_title();
        }
        Ok(())
    }

    /// The session's image as shown: filtered while F is on; `None` before a session.
    fn displayed_image(&mut self) -> Result<Option<Image>> {
        let Some(session) = &self.session else {
            return Ok(None);
        };
        let image = session.image()?;
        match &mut self.filter {
            Some(f) if self.filter_on => Ok(Some(
                f.apply(self.renderer, self.scene, &self.camera, &image)
                    .context("the filter failed")?,
            )),
            _ => Ok(Some(image)),
        }
    }

    fn present_new(&mut self, event_loop: &ActiveEventLoop) -> Result<()> {
        let Some(image) = self.displayed_image()? else {
            return Ok(());
        };
        let stops = self.exposure.stops_for(&image);
        let rgba = image.to_srgb_rgba8(stops);
        self.shown = Some(Shown { image, stops, rgba });
        self.schedule.presented(Instant::now());
        if !self.show()? {
            return Ok(());
        }
        self.update_title();
        let presented = self.script.as_mut().map(|s| {
            s.presented += 1;
            s.presented
        });
        if let (Some(n), Some((after, _))) = (presented, self.debug_resize) {
            if n == after {
                self.debug_resize_now()?;
                return Ok(());
            }
        }
        let done = self
            .script
            .as_ref()
            .and_then(|s| (s.presented == s.frames).then(|| (s.screenshot.clone(), s.exit)));
        if let Some((screenshot, exit)) = done {
            if let (Some(path), Some(shown)) = (screenshot, &self.shown) {
                save(&shown.image, &path, shown.stops)?;
            }
            if exit {
                event_loop.exit();
            }
        }
        Ok(())
    }

    /// The `--debug-resize` step: a zero size goes the way winit reports a minimize.
    fn debug_resize_now(&mut self) -> Result<()> {
        let Some((_, size)) = self.debug_resize.take() else {
            return Ok(());
        };
        if size.width == 0 || size.height == 0 {
            self.resize(size)?;
            self.restore_at = Some(Instant::now() + Duration::from_millis(200));
        } else if let Some(w) = &self.window {
            match w.request_inner_size(size) {
                Some(now) => self.resize(now)?,
                // Applied later: the Resized event restarts the script.
                None => self.awaiting = Some((size, Instant::now() + Duration::from_secs(5))),
            }
        }
        Ok(())
    }

    /// Presents the last frame again (or for the first time); false if the swapchain
    /// had to be rebuilt instead (accumulation then restarts at the new size).
    fn show(&mut self) -> Result<bool> {
        let (Some(p), Some(shown)) = (&mut self.presenter, &self.shown) else {
            return Ok(false);
        };
        let (w, h) = (shown.image.width, shown.image.height);
        if p.present(&shown.rgba, w, h)? == PresentOutcome::NeedsResize {
            if let Some(window) = &self.window {
                let size = window.inner_size();
                self.resize(size)?;
            }
            return Ok(false);
        }
        Ok(true)
    }

    fn update_title(&mut self) {
        self.last_title = Instant::now();
        let (Some(window), Some(session)) = (&self.window, &self.session) else {
            return;
        };
        let integrator = match (self.settings.mode, self.settings.reuse_primary) {
            (Mode::No, _) => "NO",
            (Mode::Pr, false) => "PR",
            (Mode::Pr, true) => "PR reuse-primary",
            (Mode::Bdpt, _) => "BDPT",
            (Mode::BdptNo, _) => "BDPT NO",
            (Mode::Wavefront, _) => "wavefront",
        };
        let filter = match (&self.filter, self.filter_on) {
            (None, _) => "unavailable",
            (Some(_), true) => "on",
            (Some(_), false) => "off",
        };
        window.set_title(&format!(
            "pathregen view | {integrator} c {} | {} spp | {:.2} Mrays/s | frame {:.0} ms | \
             filter: {filter}",
            self.settings.c,
            session.samples_per_pixel(),
            session.stats().mrays_per_s(),
            self.pass_ms,
        ));
    }

    fn key(
        &mut self,
        event_loop: &ActiveEventLoop,
        code: Option<KeyCode>,
        key: &Key,
    ) -> Result<()> {
        if matches!(key, Key::Named(NamedKey::Escape)) || code == Some(KeyCode::Escape) {
            event_loop.exit();
            return Ok(());
        }
        if self.scripted() {
            return Ok(());
        }
        let text = match key {
            Key::Character(s) => s.to_lowercase(),
            _ => String::new(),
        };
        match (code, text.as_str()) {
            (Some(KeyCode::KeyF), _) => {
                self.filter_on = self.filter.is_some() && !self.filter_on;
                if self.filter.is_none() {
                    eprintln!("filter: unavailable");
                }
                self.update_title();
                if self.filter.is_some() {
                    self.present_new(event_loop)?;
                }
            }
            (Some(KeyCode::KeyM), _) => {
                let (mode, reuse) = match (self.settings.mode, self.settings.reuse_primary) {
                    (Mode::No, _) => (Mode::Pr, false),
                    (Mode::Pr, false) => (Mode::Pr, true),
                    (Mode::Pr, true) => (Mode::Wavefront, false),
                    (Mode::Wavefront, _) => (Mode::BdptNo, false),
                    (Mode::BdptNo, _) => (Mode::Bdpt, false),
                    (Mode::Bdpt, _) => (Mode::No, false),
                };
                self.settings.mode = mode;
                self.settings.reuse_primary = reuse;
                self.restart()?;
            }
            (Some(KeyCode::NumpadAdd), _) | (_, "+") | (_, "=") => self.scale_c(true)?,
            (Some(KeyCode::NumpadSubtract), _) | (_, "-") => self.scale_c(false)?,
            (Some(KeyCode::KeyP), _) => self.save_numbered()?,
            _ => {}
        }
        Ok(())
    }

    /// c times 10 (`up`) or over 10, kept inside (0, 1): a step that would leave it is
    /// refused. Rounded to 12 significant digits so that decades stay 0.001, not
    /// 0.0010000000000000002.
    fn scale_c(&mut self, up: bool) -> Result<()> {
        let c = if up {
            self.settings.c * 10.0
        } else {
            self.settings.c / 10.0
        };
        let c: f64 = format!("{c:.11e}").parse().unwrap_or(c);
        if !(c > 1e-12 && c < 1.0) || self.renderer.cut_depth(c).is_err() {
            eprintln!("c stays {} ({c} is outside (0, 1))", self.settings.c);
            return Ok(());
        }
        self.settings.c = c;
        eprintln!("c = {c}");
        self.restart()
    }

    /// P: the current image as view-NNNN.exr and .png in the current folder.
    fn save_numbered(&mut self) -> Result<()> {
        let Some(image) = self.displayed_image()? else {
            return Ok(());
        };
        let n = (0..10000)
            .find(|n| {
                !Path::new(&format!("view-{n:04}.exr")).exists()
                    && !Path::new(&format!("view-{n:04}.png")).exists()
            })
            .context("view-0000 .. view-9999 all exist in the current folder")?;
        let exr = PathBuf::from(format!("view-{n:04}.exr"));
        image.write_exr(&exr)?;
        eprintln!("wrote {}", exr.display());
        let png = exr.with_extension("png");
        image.write_png(&png, self.exposure.stops_for(&image))?;
        eprintln!("wrote {}", png.display());
        Ok(())
    }
}

/// The screenshot: linear EXR if the name ends .exr, else (.png, checked at the start)
/// an sRGB PNG.
fn save(image: &Image, path: &Path, exposure: f32) -> Result<()> {
    let exr = path
        .extension()
        .is_some_and(|e| e.eq_ignore_ascii_case("exr"));
    if exr {
        image.write_exr(path)?;
    } else {
        image.write_png(path, exposure)?;
    }
    eprintln!("wrote {}", path.display());
    Ok(())
}

impl ApplicationHandler for Viewer<'_, '_> {
    fn resumed(&mut self, event_loop: &ActiveEventLoop) {
        if self.window.is_some() {
            return;
        }
        let attributes = Window::default_attributes()
            .with_title("pathregen view")
            .with_inner_size(PhysicalSize::new(self.settings.width, self.settings.height));
        let window = match event_loop.create_window(attributes) {
            Ok(w) => Arc::new(w),
            Err(e) => {
                let e = anyhow::anyhow!(no_display(&format!("cannot create a window ({e})")));
                return self.fail(event_loop, e);
            }
        };
        let size = window.inner_size();
        let presenter = Presenter::new(self.ctx, window.clone(), size.width, size.height);
        match presenter {
            Ok(p) => self.presenter = Some(p),
            Err(e) => return self.fail(event_loop, anyhow::Error::new(e)),
        }
        self.window = Some(window);
        if let Err(e) = self.restart() {
            self.fail(event_loop, e);
        }
        self.last_turn = Instant::now();
    }

    fn window_event(&mut self, event_loop: &ActiveEventLoop, _id: WindowId, event: WindowEvent) {
        let result = match event {
            WindowEvent::CloseRequested => {
                event_loop.exit();
                Ok(())
            }
            WindowEvent::Resized(size) => {
                let current = self.presenter.as_ref().map(|p| p.extent());
                if current == Some((size.width, size.height)) {
                    Ok(())
                } else {
                    self.resize(size)
                }
            }
            WindowEvent::RedrawRequested => self.show().map(|_| ()),
            WindowEvent::Occluded(hidden) => {
                self.occluded = hidden;
                Ok(())
            }
            WindowEvent::Focused(false) => {
                self.held.clear();
                self.drag = None;
                Ok(())
            }
            WindowEvent::KeyboardInput { event, .. } => {
                let code = match event.physical_key {
                    PhysicalKey::Code(c) => Some(c),
                    PhysicalKey::Unidentified(_) => None,
                };
                if event.state == ElementState::Pressed {
                    if let Some(c) = code {
                        self.held.insert(c);
                    }
                    if event.repeat {
                        Ok(())
                    } else {
                        self.key(event_loop, code, &event.logical_key)
                    }
                } else {
                    if let Some(c) = code {
                        self.held.remove(&c);
                    }
                    Ok(())
                }
            }
            WindowEvent::MouseInput {
                state,
                button: MouseButton::Left,
                ..
            } => {
                if state == ElementState::Released {
                    self.drag = None;
                } else {
                    self.drag = Some((f64::NAN, f64::NAN));
                }
                Ok(())
            }
            WindowEvent::CursorMoved { position, .. } => {
                if let Some((x, y)) = self.drag {
                    if x.is_finite() {
                        self.look.0 += position.x - x;
                        self.look.1 += position.y - y;
                    }
                    self.drag = Some((position.x, position.y));
                }
                Ok(())
            }
            _ => Ok(()),
        };
        if let Err(e) = result {
            self.fail(event_loop, e);
        }
    }

    fn about_to_wait(&mut self, event_loop: &ActiveEventLoop) {
        if self.error.is_some() || self.window.is_none() {
            return;
        }
        if let Err(e) = self.turn(event_loop) {
            self.fail(event_loop, e);
        }
    }

    fn exiting(&mut self, _event_loop: &ActiveEventLoop) {
        // The surface goes before the window, while the connection is still open.
        self.session = None;
        self.presenter = None;
        self.window = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_resting_camera_is_shown_at_doubling_intervals_up_to_the_cap() {
        let t0 = Instant::now();
        let mut s = Schedule::new(t0);
        assert!(s.due(t0), "a new session's first pass is shown at once");
        let mut now = t0;
        let mut gaps = Vec::new();
        for _ in 0..10 {
            s.presented(now);
            let gap = s.next - now;
            assert!(!s.due(now + gap - Duration::from_millis(1)));
            assert!(s.due(now + gap));
            gaps.push(gap.as_secs_f64());
            now += gap;
        }
        let want = [0.1, 0.2, 0.4, 0.8, 1.6, 3.2, 6.4, 10.0, 10.0, 10.0];
        for (g, w) in gaps.iter().zip(want) {
            assert!((g - w).abs() < 1e-9, "{gaps:?}");
        }
    }
}
