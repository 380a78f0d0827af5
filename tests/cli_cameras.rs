//! Cameras from the command line: negative vector flags, `--camera`, orthographic
//! cameras, automatic framing inside enclosed scenes.

mod common;

use common::cli::*;
use pathregen::output::Image;

#[test]
fn vector_flags_take_negative_numbers() {
    let d = tmp("negative");
    // Upside down (up = -y) and from the lower left: the floor (normal +y) is at the top.
    let o = run_in(
        &d,
        &[
            "render",
            "--aov",
            "normal",
            "--width",
            "16",
            "--height",
            "16",
            "--camera-pos",
            "-0.2,-0.1,3.9",
            "--camera-target=0,0,0",
            "--camera-up",
            "0,-1,0",
            "--exposure",
            "-1",
            "-o",
            "n.exr",
        ],
    );
    assert_ok(&o, "negative vectors");
    let img = Image::read_exr(&d.join("n.aov-normal.exr")).unwrap();
    let top = img.get(8, 1);
    assert!(top[1] > 0.99, "the floor is not at the top: {top:?}");
    // A value that is not a vector is still rejected, naming the flag.
    let o = run_in(&d, &["render", "--camera-pos", "-1,-2"]);
    assert_fails(&o, "two numbers", "--camera-pos");
}
