//! Crash markers and the watchdog (kajiya's markers): a submission that outlives
//! `--gpu-timeout` fails naming the dispatch the GPU had reached, read from the marker
//! the GPU writes before each dispatch, not the last one recorded. A hidden debug flag
//! records a dispatch that stalls until released before the first batch's last
//! path-tracing dispatch, which the film accumulation follows in the same submission.

mod common;

use common::cli::*;

#[test]
fn the_watchdog_names_the_dispatch_the_gpu_reached() {
    let d = tmp("watchdog");
    for mode in ["no", "pr"] {
        let o = run_in(
            &d,
            &[
                "render",
                "--mode",
                mode,
                "--width",
                "16",
                "--height",
                "16",
                "--spp",
                "1",
                "--gpu-timeout",
                "3",
                "--debug-stall",
                "-o",
                "s.exr",
            ],
        );
        let e = assert_fails(&o, mode, "did not finish a submission within 3 s");
        assert!(
            e.contains(
                "reached 'debug_stall' (dispatch 1 of 3; the last recorded was 'accumulate_film')"
            ),
            "{mode}: {e}"
        );
        assert!(files(&d).is_empty(), "{mode}: wrote {:?}", files(&d));
    }
    // Without a stall the watchdog stays quiet.
    let o = run_in(
        &d,
        &[
            "render",
            "--width",
            "16",
            "--height",
            "16",
            "--spp",
            "2",
            "--gpu-timeout",
            "60",
            "-o",
            "ok.exr",
        ],
    );
    assert_ok(&o, "render under the watchdog");
    let o = run_in(&d, &["render", "--gpu-timeout", "0"]);
    assert_fails(&o, "--gpu-timeout 0", "not a positive number of seconds");
}
