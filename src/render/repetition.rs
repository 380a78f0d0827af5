//! Repeated timings for benchmarks: warm-up dispatches until the GPU's clocks have
//! settled, then the measured ones.
//!
//! Why: an idle H100 drops its SM clock to 345 MHz and raises it only under load. A
//! benchmark dispatch timed after the host has worked alone for a while (loading a
//! scene, making the next ray set) ran up to 5.7x slow, which is 1 980 / 345 MHz
//! (docs/results/gpu/h100-wave6).

use super::{RenderError, RenderSettings, RenderStats, Renderer};
use crate::scene::Camera;
use std::time::{Duration, Instant};

/// How to repeat a timed dispatch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Repetition {
    /// Dispatches that are timed and reported (at least one).
    pub measured: usize,
    /// GPU time spent on unreported dispatches first. Warm-up goes on past it until two
    /// dispatches in a row agree within [`SETTLED`], for at most [`MAX_WARM_UP_FACTOR`]
    /// times this long in wall time (zero: no warm-up).
    pub warm_up: Duration,
}

impl Repetition {
    /// `measured` dispatches, no warm-up.
    pub fn cold(measured: usize) -> Self {
        Self {
            measured,
            warm_up: Duration::ZERO,
        }
    }
}

/// Two warm-up dispatches in a row within this fraction of each other count as settled.
pub const SETTLED: f64 = 0.02;

/// Warm-up stops after this many times `Repetition::warm_up` in wall time (plus one
/// second), settled or not; [`Repeated::settled`] says which.
pub const MAX_WARM_UP_FACTOR: u32 = 4;

/// The wall time a warm-up of `warm_up` GPU time may take at most.
pub fn warm_up_budget(warm_up: Duration) -> Duration {
    warm_up * MAX_WARM_UP_FACTOR + Duration::from_secs(1)
}

/// The GPU milliseconds of each dispatch.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Repeated {
    /// The warm-up dispatches, in order.
    pub warm_up_ms: Vec<f64>,
    /// The measured dispatches, in order.
    pub ms: Vec<f64>,
    /// Whether the warm-up ended with two dispatches that agreed (true without warm-up).
    pub settled: bool,
}

/// Runs `dispatch` (which returns its GPU milliseconds) as `rep` says.
pub fn repeat(
    rep: Repetition,
    mut dispatch: impl FnMut() -> Result<f64, RenderError>,
) -> Result<Repeated, RenderError> {
    let mut out = Repeated {
        settled: rep.warm_up.is_zero(),
        ..Default::default()
    };
    if !rep.warm_up.is_zero() {
        let budget = warm_up_budget(rep.warm_up);
        let start = Instant::now();
        let mut gpu_ms = 0.0;
        loop {
            let ms = dispatch()?;
            gpu_ms += ms;
            let previous = out.warm_up_ms.last().copied();
            out.warm_up_ms.push(ms);
            out.settled = previous.is_some_and(|p| (ms - p).abs() <= SETTLED * p.max(ms));
            let warm = gpu_ms >= rep.warm_up.as_secs_f64() * 1e3;
            if (warm && out.settled) || start.elapsed() >= budget {
                break;
            }
        }
    }
    for _ in 0..rep.measured.max(1) {
        out.ms.push(dispatch()?);
    }
    Ok(out)
}

impl Renderer<'_> {
    /// As [`Renderer::render`] for a benchmark: one pass that builds the pipelines, then
    /// unmeasured passes until `warm_up` of GPU time has passed (for at most
    /// [`MAX_WARM_UP_FACTOR`] times that long in wall time, plus one second), then the
    /// measured render of `spp` passes, whose statistics are returned.
    pub fn render_warm(
        &self,
        settings: &RenderSettings,
        camera: &Camera,
        spp: u32,
        warm_up: Duration,
    ) -> Result<RenderStats, RenderError> {
        self.render(settings, camera, 1)?;
        if !warm_up.is_zero() {
            let mut session = self.session(settings, camera)?;
            let start = Instant::now();
            let budget = warm_up_budget(warm_up);
            while session.stats().trace_ms() < warm_up.as_secs_f64() * 1e3
                && start.elapsed() < budget
            {
                session.run_pass(u32::MAX)?;
            }
        }
        Ok(self.render(settings, camera, spp)?.1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A dispatch that speeds up from 10 ms to 2 ms, 20% a dispatch, as a clock ramps.
    fn ramp() -> impl FnMut() -> Result<f64, RenderError> {
        let mut ms = 10.0f64;
        move || {
            let now = ms;
            ms = (ms * 0.8).max(2.0);
            Ok(now)
        }
    }

    #[test]
    fn warm_up_runs_until_the_dispatches_settle_and_then_measures() {
        let rep = Repetition {
            measured: 3,
            warm_up: Duration::from_millis(5),
        };
        let r = repeat(rep, ramp()).unwrap();
        assert!(r.settled);
        // 10, 8, 6.4, 5.12, 4.1, 3.28, 2.62, 2.1, 2, 2: settled at the second 2.
        assert_eq!(r.warm_up_ms.len(), 10, "{:?}", r.warm_up_ms);
        assert_eq!(r.ms, vec![2.0; 3]);
    }

    #[test]
    fn no_warm_up_measures_from_the_first_dispatch() {
        let r = repeat(Repetition::cold(2), ramp()).unwrap();
        assert!(r.warm_up_ms.is_empty() && r.settled);
        assert_eq!(r.ms, vec![10.0, 8.0]);
    }

    #[test]
    fn warm_up_that_never_settles_stops_at_its_budget_and_says_so() {
        let rep = Repetition {
            measured: 1,
            warm_up: Duration::from_millis(1),
        };
        let mut flip = false;
        let start = Instant::now();
        let r = repeat(rep, || {
            flip = !flip;
            std::thread::sleep(Duration::from_millis(20));
            Ok(if flip { 1.0 } else { 2.0 })
        })
        .unwrap();
        assert!(!r.settled);
        let limit = warm_up_budget(rep.warm_up);
        assert!(start.elapsed() >= limit, "{:?}", start.elapsed());
        assert_eq!(r.ms.len(), 1);
    }
}
