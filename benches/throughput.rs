//! `cargo bench`: runs `pathregen bench` (BVH build time, closest-hit Mrays/s for primary
//! and random rays, NO vs PR at equal spp and equal time) on the default device and
//! writes target/bench.json. Flags after `--` are passed through, e.g.
//! `cargo bench -- --width 256 --height 256 --spp 1 --time 5`.

fn main() {
    let mut args: Vec<String> = std::env::args()
        .skip(1)
        .filter(|a| a != "--bench")
        .collect();
    if !args.iter().any(|a| a == "--json") {
        args.push("--json".into());
        args.push(concat!(env!("CARGO_MANIFEST_DIR"), "/target/bench.json").into());
    }
    let status = std::process::Command::new(env!("CARGO_BIN_EXE_pathregen"))
        .arg("bench")
        .args(&args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .status()
        .expect("running pathregen bench");
    std::process::exit(status.code().unwrap_or(1));
}
