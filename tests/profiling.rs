//! Profiling counters (Figures 1 and 2): active <= total lanes, total = subgroups x
//! subgroup size, PR's regeneration phase fully busy but for lanes whose pixel work is
//! over, NO's utilization falling with the bounce index; the CLI's JSON has every key.

mod common;

use pathregen::render::{Mode, RenderSettings, Renderer};

fn profile(
    renderer: &Renderer,
    scene: &pathregen::scene::Scene,
    mode: Mode,
    reuse_primary: bool,
) -> (pathregen::render::ProfileData, u32) {
    let s = RenderSettings {
        mode,
        width: 32,
        height: 32,
        tr: 30,
        profile: true,
        reuse_primary,
        ..Default::default()
    };
    let mut session = renderer.session(&s, &scene.camera).unwrap();
    session.run_pass(u32::MAX).unwrap();
    session.run_pass(u32::MAX).unwrap();
    (session.profile(), session.cut.lm)
}

#[test]
fn subgroup_counters_are_consistent() {
    let ctx = common::gpu();
    let sg = ctx.info().subgroup_size as u64;
    assert!(sg >= 1, "subgroup size read from the device");
    let mut scene = pathregen::scene::cornell_box();
    // ρS about 0.5, as the paper's Figure 1 scene.
    scene.scale_reflectance((0.5 / scene.mean_reflectance()) as f32, 0.99);
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    for (mode, reuse) in [
        (Mode::No, false),
        (Mode::Pr, false),
        (Mode::Pr, true),
        (Mode::BdptNo, false),
        (Mode::Bdpt, false),
    ] {
        let (p, lm) = profile(&renderer, &scene, mode, reuse);
        assert!(!p.bounces.is_empty());
        for (i, [active, total, subgroups]) in p.bounces.iter().enumerate() {
            assert!(
                active <= total,
                "{mode:?} bounce {i}: {active} active > {total} total"
            );
            assert_eq!(
                *total,
                subgroups * sg,
                "{mode:?} bounce {i}: total lanes != subgroups x {sg}"
            );
        }
        let util: Vec<f64> = p
            .bounces
            .iter()
            .map(|b| b[0] as f64 / b[1].max(1) as f64)
            .collect();
        match mode {
            Mode::No | Mode::BdptNo => {
                assert!(p.bounces.len() <= lm as usize);
                assert!(util[0] > 0.99, "bounce 0 is every camera ray: {}", util[0]);
                for b in 1..util.len().min(6) {
                    assert!(
                        util[b] <= util[b - 1] + 0.02,
                        "NO utilization rises at bounce {b}: {util:?}"
                    );
                }
                assert!(
                    util[4] < 0.5 * util[0],
                    "NO utilization does not fall: {util:?}"
                );
            }
            Mode::Pr | Mode::Bdpt if !reuse => {
                // Lanes draw samples from the pool: every lane is busy until it is
                // empty, some 10 bounces on here (BDPT's batches are smaller: their
                // light subpaths must fit).
                let busy = if mode == Mode::Bdpt { 4 } else { 8 };
                for b in 1..busy {
                    let [active, total, _] = p.bounces[b];
                    assert!(
                        active as f64 >= 0.99 * total as f64,
                        "PR regeneration bounce {b}: {active} of {total} lanes busy"
                    );
                }
                // A subgroup that finds the pool empty leaves the regeneration
                // dispatch, so its drained tail is the closing phase's.
                let [regen_active, regen_total] = p.phase_lanes[0];
                let [_, close_total] = p.phase_lanes[1];
                assert!(regen_total > 0 && close_total > 0, "{:?}", p.phase_lanes);
                let u = p.regeneration_utilization().unwrap();
                assert!(
                    u >= 0.97,
                    "regeneration utilization {u}: {regen_active} of {regen_total}"
                );
                let all: u64 = p.bounces.iter().map(|b| b[1]).sum();
                assert_eq!(
                    regen_total + close_total,
                    all,
                    "the phases split every bounce"
                );
            }
            _ => {
                // Lanes with no restart are those whose camera ray missed (pixel work over).
                let done = p.restarts_histogram[0];
                let lanes = p.restarts_histogram.iter().sum::<u64>();
                assert_eq!(lanes, 2 * 32 * 32, "one histogram entry per lane and pass");
                for b in 1..30 {
                    let [active, total, _] = p.bounces[b];
                    assert!(
                        total - active <= done + total / 100,
                        "PR regeneration bounce {b}: {} idle lanes, {done} lanes done",
                        total - active
                    );
                }
            }
        }
    }
    common::assert_clean(&ctx);
}

#[test]
fn profile_json_has_every_key_and_charts() {
    let dir = common::Scratch::new("profile");
    for mode in ["pr", "no"] {
        let json = dir.join(format!("{mode}.json"));
        let o = std::process::Command::new(env!("CARGO_BIN_EXE_pathregen"))
            .args([
                "profile", "--mode", mode, "--width", "16", "--height", "16", "--spp", "1", "--tr",
                "10", "--json",
            ])
            .arg(&json)
            .output()
            .unwrap();
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let v: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
        for key in [
            "device",
            "driver",
            "subgroup_size",
            "mode",
            "width",
            "height",
            "spp",
            "rho_s",
            "lm",
            "tr",
            "bounces",
            "dispatches",
            "rays",
            "mrays_per_s",
            "paths_completed",
            "mean_path_length",
        ] {
            assert!(v.get(key).is_some(), "{mode}: missing key {key}");
        }
        for key in ["index", "active_lanes", "total_lanes", "active_subgroups"] {
            assert!(
                v["bounces"][0].get(key).is_some(),
                "{mode}: bounces lack {key}"
            );
        }
        for key in ["camera", "extension", "shadow"] {
            assert!(v["rays"].get(key).is_some());
        }
        let names: Vec<&str> = v["dispatches"]
            .as_array()
            .unwrap()
            .iter()
            .map(|d| d["name"].as_str().unwrap())
            .collect();
        if mode == "pr" {
            assert!(v.get("restarts_histogram").is_some());
            assert!(
                names.contains(&"regeneration") && names.contains(&"closing"),
                "{names:?}"
            );
            assert!(dir.join("pr-fig2.png").is_file());
        }
        assert!(dir.join(format!("{mode}-fig1.png")).is_file());
    }
}
