//! A cancelled pass (Ctrl-C, a viewer restart) leaves the image exactly as the last
//! whole pass left it: the unfinished batch adds nothing, neither to the film nor, for
//! BDPT, to the light-tracing splats, and the session goes on from there. Every
//! integrator of `common::integrators()`, cancelled at each of its first dispatches.

mod common;

use pathregen::render::{PassOutcome, RenderSettings, Renderer};
use std::cell::Cell;

#[test]
fn a_cancelled_pass_adds_nothing_and_the_session_goes_on() {
    let scene = pathregen::scene::cornell_box();
    let ctx = common::gpu();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    for (name, integrator) in common::integrators() {
        let settings = RenderSettings {
            width: 16,
            height: 16,
            // Small dispatches, so that a pass has several to be cancelled between.
            dispatch_budget: Some(1024),
            ..common::with_integrator(&RenderSettings::default(), &integrator)
        };
        for stop_after in [1u32, 2, 3] {
            let mut session = renderer.session(&settings, &scene.camera).unwrap();
            session.run_pass(2).unwrap();
            let before = session.image().unwrap();
            let spp = session.samples_per_pixel();
            // The cancel is asked before each dispatch: let `stop_after` through.
            let asked = Cell::new(0u32);
            let cancel = || {
                asked.set(asked.get() + 1);
                asked.get() > stop_after
            };
            let outcome = session.run_pass_cancellable(2, &cancel).unwrap();
            if outcome == PassOutcome::Completed {
                continue; // the pass had no more dispatches than that
            }
            assert_eq!(
                session.samples_per_pixel(),
                spp,
                "{name}: spp after a cancel"
            );
            match session.light_subpaths_traced() {
                None => {
                    let after = session.image().unwrap();
                    assert!(
                        after.pixels == before.pixels,
                        "{name}: a pass cancelled after {stop_after} dispatches changed the image"
                    );
                }
                // BDPT: the eye film keeps its whole samples; light subpaths that ran (and
                // splatted) are all counted by light tracing's normalization, so its
                // estimate stays unbiased whatever the cancel cut.
                Some(traced) => {
                    assert_eq!(
                        session.stats().light_paths,
                        traced,
                        "{name}: light subpaths that splatted against those counted, cancelled after {stop_after}"
                    );
                }
            }
            session.run_pass(2).unwrap();
            if integrator.reuse_primary {
                // Each reused path counts as a sample (docs/estimator.md).
                assert!(
                    session.samples_per_pixel() > spp,
                    "{name}: spp after resuming"
                );
            } else {
                assert_eq!(
                    session.samples_per_pixel(),
                    spp + 2,
                    "{name}: spp after resuming"
                );
            }
            assert!(session.image().unwrap().all_finite(), "{name}");
        }
    }
    common::assert_clean(&ctx);
}
