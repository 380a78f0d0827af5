//! Profiling counters (Figures 1 and 2): active <= total lanes, total = subgroups x
//! subgroup size, PR's regeneration phase fully busy but for lanes whose pixel work is
//! over, NO's utilization falling with the bounce index; the CLI's JSON has every key.

mod common;

use pathregen::render::{CycleCounts, Mode, RenderSettings, Renderer};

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

/// The cycle profile (`profile_cycles`): its sections nest within each phase's dispatch
/// cycles, every traced ray visits the root at least, a step's lanes are 1 to a subgroup,
/// NO has no regeneration phase, and the estimate is the unprofiled one bit for bit.
#[test]
fn cycle_profile_is_consistent() {
    use pathregen::render::shared::profile_cycles as c;
    let ctx = common::gpu();
    if !ctx.has_subgroup_clock() {
        eprintln!(
            "SKIPPED: {} offers no subgroup clock (VK_KHR_shader_clock), so the cycle \
             profile cannot run here",
            ctx.info().name
        );
        return;
    }
    let sg = ctx.info().subgroup_size as u64;
    let scene = pathregen::scene::cornell_box();
    let renderer = Renderer::new(&ctx, &scene).unwrap();
    for mode in [Mode::No, Mode::Pr] {
        let plain = RenderSettings {
            mode,
            width: 32,
            height: 32,
            tr: 30,
            ..Default::default()
        };
        let timed = RenderSettings {
            profile: true,
            profile_cycles: CycleCounts {
                sections: true,
                steps: true,
            },
            ..plain.clone()
        };
        let mut session = renderer.session(&timed, &scene.camera).unwrap();
        session.run_pass(u32::MAX).unwrap();
        session.run_pass(u32::MAX).unwrap();
        let cycles = session.profile().cycles.expect("cycles were asked for");
        let st = session.stats();
        let rays = st.camera_rays + st.extension_rays + st.shadow_rays;
        let node_lanes = cycles.counter(None, c::NODE_LANES);
        assert!(
            node_lanes >= rays,
            "{mode:?}: {node_lanes} node visits for {rays} rays, each visits the root"
        );
        for phase in [0, 1] {
            let n = |k| cycles.counter(Some(phase), k);
            if mode == Mode::No && phase == 0 {
                assert!(cycles.phases[0].iter().all(|&v| v == 0), "NO regenerates");
                continue;
            }
            let what = format!("{mode:?} phase {phase}: {:?}", cycles.phases[phase]);
            assert!(n(c::DISPATCH) > 0, "{what}");
            assert!(n(c::VERTEX) <= n(c::DISPATCH), "{what}");
            assert!(n(c::EXTENSION) <= n(c::VERTEX), "{what}");
            assert!(n(c::SHADOW) <= n(c::VERTEX), "{what}");
            assert!(n(c::VERTEX) + n(c::RESTART) <= n(c::DISPATCH), "{what}");
            assert_eq!(
                n(c::RESTART) > 0,
                phase == 0,
                "restarts in PR's regeneration only: {what}"
            );
            for (steps, lanes) in [
                (n(c::NODE_STEPS), n(c::NODE_LANES)),
                (n(c::TRIANGLE_STEPS), n(c::TRIANGLE_LANES)),
            ] {
                assert!(steps > 0 && steps <= lanes && lanes <= steps * sg, "{what}");
            }
        }
        let shares = cycles.shares(None).unwrap();
        assert!(shares.other >= 0.0 && shares.other <= 1.0, "{shares:?}");
        let bits = |s: &pathregen::render::Session| -> Vec<u32> {
            let image = s.image().unwrap();
            image.pixels.iter().flatten().map(|v| v.to_bits()).collect()
        };
        let mut unprofiled = renderer.session(&plain, &scene.camera).unwrap();
        unprofiled.run_pass(u32::MAX).unwrap();
        unprofiled.run_pass(u32::MAX).unwrap();
        assert!(
            bits(&session) == bits(&unprofiled),
            "{mode:?}: the cycle profile changed the image"
        );
    }
    // Each half alone counts only its own counters.
    for (sections, steps) in [(true, false), (false, true)] {
        let s = RenderSettings {
            width: 32,
            height: 32,
            tr: 30,
            profile: true,
            profile_cycles: CycleCounts { sections, steps },
            ..Default::default()
        };
        let mut session = renderer.session(&s, &scene.camera).unwrap();
        session.run_pass(u32::MAX).unwrap();
        let cycles = session.profile().cycles.unwrap();
        assert_eq!(
            cycles.counter(None, c::DISPATCH) > 0,
            sections,
            "{cycles:?}"
        );
        assert_eq!(cycles.counter(None, c::NODE_STEPS) > 0, steps, "{cycles:?}");
        // What a half did not count has no shares or widths, whatever its words hold.
        assert_eq!(cycles.shares(None).is_some(), sections, "{cycles:?}");
        assert_eq!(
            cycles.traversal_widths(None).0.is_some(),
            steps,
            "{cycles:?}"
        );
    }
    let bdpt = RenderSettings {
        mode: Mode::Bdpt,
        width: 32,
        height: 32,
        profile: true,
        profile_cycles: CycleCounts {
            sections: true,
            steps: false,
        },
        ..Default::default()
    };
    let err = renderer
        .session(&bdpt, &scene.camera)
        .err()
        .expect("BDPT has no cycle profile");
    assert!(err.to_string().contains("cycle profile"), "{err}");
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
