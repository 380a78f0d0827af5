//! One frame on several devices in one process. The frame's samples are cut into
//! ranges; each device, in its own thread with its own context, takes the next range
//! whenever it finishes one (faster devices take more), and the host adds the ranges'
//! sums. A sample is the same on any device (seeded by pixel, sample index and seed), so
//! the frame equals a single-device render to float rounding. A device that fails
//! (device loss or any GPU error) is reported, and its range goes back to the others.

use super::{RenderError, RenderSettings, Renderer};
use crate::gpu::{Context, GpuError, GpuOptions};
use crate::scene::{Camera, Scene, SceneBvh};
use std::collections::VecDeque;
use std::sync::{Condvar, Mutex};
use std::time::{Duration, Instant};

/// What one device did.
#[derive(Clone, Debug, Default)]
pub struct DeviceShare {
    /// The selector it was opened with and its name.
    pub selector: String,
    pub name: String,
    /// Samples per pixel it rendered (in whole ranges).
    pub samples: u32,
    pub rays: u64,
    /// Seconds spent rendering (device open and BVH upload excluded).
    pub seconds: f64,
    /// Why it stopped early, if it did.
    pub lost: Option<String>,
}

/// A frame rendered on several devices.
pub struct MultiFrame {
    pub sums: Vec<[f64; 3]>,
    pub counts: Vec<f64>,
    pub devices: Vec<DeviceShare>,
    pub wall: Duration,
}

/// For tests of device loss: the first device to render the range that starts at
/// `range_start` fails as if it were lost.
#[derive(Clone, Copy, Debug)]
pub struct InjectedFault {
    pub range_start: u32,
}

struct Shared {
    queue: VecDeque<(u32, u32)>,
    sums: Vec<[f64; 3]>,
    counts: Vec<f64>,
    /// Ranges being rendered: while any is, an idle device waits, since a failing
    /// device puts its range back.
    busy: usize,
}

struct Frame {
    state: Mutex<Shared>,
    changed: Condvar,
}

impl Frame {
    /// The next range to render, or `None` once the queue is empty and no range is in
    /// flight.
    fn take(&self) -> Option<(u32, u32)> {
        let mut s = self.state.lock().ok()?;
        loop {
            if let Some(r) = s.queue.pop_front() {
                s.busy += 1;
                return Some(r);
            }
            if s.busy == 0 {
                return None;
            }
            s = self.changed.wait(s).ok()?;
        }
    }

    /// Adds a finished range's sums.
    fn add(&self, sums: &[[f64; 3]], counts: &[f64]) {
        if let Ok(mut s) = self.state.lock() {
            for (acc, v) in s.sums.iter_mut().zip(sums) {
                for (a, b) in acc.iter_mut().zip(v) {
                    *a += b;
                }
            }
            for (acc, v) in s.counts.iter_mut().zip(counts) {
                *acc += v;
            }
            s.busy -= 1;
        }
        self.changed.notify_all();
    }

    /// Puts an unfinished range back for the other devices.
    fn give_back(&self, range: (u32, u32)) {
        if let Ok(mut s) = self.state.lock() {
            s.queue.push_front(range);
            s.busy -= 1;
        }
        self.changed.notify_all();
    }
}

/// Renders samples `settings.first_sample ..` + `spp` of every pixel on the devices
/// named by `selectors` (indices or name parts, as `GpuOptions::device`), in ranges
/// of `range_len` samples.
pub fn render_on_devices(
    selectors: &[String],
    scene: &Scene,
    camera: &Camera,
    settings: &RenderSettings,
    spp: u32,
    range_len: u32,
    fault: Option<InjectedFault>,
) -> Result<MultiFrame, RenderError> {
    if selectors.is_empty() {
        return Err(RenderError::Settings("no devices to render on".into()));
    }
    let pixels = settings.width as usize * settings.height as usize;
    let range_len = range_len.max(1);
    let first = settings.first_sample;
    let end = first
        .checked_add(spp)
        .ok_or_else(|| RenderError::Settings("sample indices past 2^32".into()))?;
    let queue: VecDeque<(u32, u32)> = (first..end)
        .step_by(range_len as usize)
        .map(|s| (s, (s + range_len).min(end)))
        .collect();
    let shared = Frame {
        state: Mutex::new(Shared {
            queue,
            sums: vec![[0.0; 3]; pixels],
            counts: vec![0.0; pixels],
            busy: 0,
        }),
        changed: Condvar::new(),
    };
    let bvh = SceneBvh::build(scene);
    let fault_armed = std::sync::atomic::AtomicBool::new(fault.is_some());
    let started = Instant::now();
    let devices: Vec<DeviceShare> = std::thread::scope(|s| {
        let handles: Vec<_> = selectors
            .iter()
            .map(|sel| {
                let (shared, bvh, armed) = (&shared, &bvh, &fault_armed);
                let fault = fault.map(|f| (f, armed));
                s.spawn(move || device_worker(sel, scene, bvh, camera, settings, shared, fault))
            })
            .collect();
        handles
            .into_iter()
            .zip(selectors)
            .map(|(h, sel)| {
                h.join().unwrap_or_else(|_| DeviceShare {
                    selector: sel.clone(),
                    lost: Some("its thread panicked".into()),
                    ..Default::default()
                })
            })
            .collect()
    });
    let shared = shared
        .state
        .into_inner()
        .map_err(|_| RenderError::Settings("a device thread poisoned the frame".into()))?;
    if !shared.queue.is_empty() {
        let why: Vec<String> = devices
            .iter()
            .map(|d| format!("{}: {}", d.selector, d.lost.as_deref().unwrap_or("stopped")))
            .collect();
        return Err(RenderError::Settings(format!(
            "every device stopped before the frame was done ({})",
            why.join("; ")
        )));
    }
    Ok(MultiFrame {
        sums: shared.sums,
        counts: shared.counts,
        devices,
        wall: started.elapsed(),
    })
}

fn device_worker(
    selector: &str,
    scene: &Scene,
    bvh: &SceneBvh,
    camera: &Camera,
    settings: &RenderSettings,
    shared: &Frame,
    fault: Option<(InjectedFault, &std::sync::atomic::AtomicBool)>,
) -> DeviceShare {
    let mut share = DeviceShare {
        selector: selector.to_string(),
        ..Default::default()
    };
    let result = (|| -> Result<(), RenderError> {
        let ctx = Context::new(&GpuOptions {
            device: Some(selector.to_string()),
            validation: None,
            ..Default::default()
        })?;
        share.name = ctx.info().name.clone();
        let renderer = Renderer::with_bvh(&ctx, scene, bvh)?;
        loop {
            let Some((from, to)) = shared.take() else {
                return Ok(());
            };
            let t = Instant::now();
            let rendered = (|| {
                let fire = fault.is_some_and(|(f, armed)| {
                    f.range_start == from && armed.swap(false, std::sync::atomic::Ordering::SeqCst)
                });
                if fire {
                    return Err(RenderError::Gpu(GpuError::DeviceLost {
                        last_dispatch: "no dispatch (an injected fault)".into(),
                    }));
                }
                let s = RenderSettings {
                    first_sample: from,
                    ..settings.clone()
                };
                let mut session = renderer.session(&s, camera)?;
                session.run_until(to - from)?;
                Ok((session.sums()?, session.stats().rays()))
            })();
            match rendered {
                Ok(((sums, counts), rays)) => {
                    shared.add(&sums, &counts);
                    share.samples += to - from;
                    share.rays += rays;
                    share.seconds += t.elapsed().as_secs_f64();
                }
                Err(e) => {
                    shared.give_back((from, to));
                    return Err(e);
                }
            }
        }
    })();
    if let Err(e) = result {
        share.lost = Some(e.to_string());
    }
    share
}
