//! The paper generator: periodic (seamless) maps in [0, 1], distinct papers, and the shipped files in
//! `assets/substrates/` are exactly what the generator makes.

mod common;

use atelier::substrate::{Paper, generate, inclination_percentiles, raw_height};

#[test]
fn papers_are_periodic_and_stay_in_range() {
    for paper in Paper::ALL {
        // Seamless: the height one period away is the same height, everywhere.
        for i in 0..200 {
            let u = (f64::from(i) * 0.618_034).fract();
            let v = (f64::from(i) * 0.414_214).fract();
            let h = raw_height(paper, u, v, 3);
            for (du, dv) in [(1.0, 0.0), (0.0, 1.0), (-1.0, 0.0), (1.0, -1.0)] {
                let g = raw_height(paper, u + du, v + dv, 3);
                assert!(
                    (h - g).abs() < 1e-9,
                    "{}: height at ({u}, {v}) is {h} but {g} one period away",
                    paper.name()
                );
            }
            // Not trivially periodic: part of a period away the paper differs.
            let half = raw_height(paper, u + 0.371, v + 0.13, 3);
            assert!((h - half).abs() > 0.0, "{} is constant", paper.name());
        }
        let map = generate(paper, 128, 3);
        assert!(map.height.iter().all(|h| (0.0..=1.0).contains(h)));
        let (lo, hi) = map
            .height
            .iter()
            .fold((1.0f64, 0.0f64), |(lo, hi), h| (lo.min(*h), hi.max(*h)));
        assert!(hi - lo > 0.3, "{}: height range {lo}..{hi}", paper.name());
    }
}

#[test]
fn rough_paper_is_steeper_than_cold_press_than_smooth() {
    let spread = |p: Paper| {
        let (lo, hi) = inclination_percentiles(&generate(p, 256, 1), 0.5);
        hi - lo
    };
    let (rough, cold, smooth) = (
        spread(Paper::Rough),
        spread(Paper::ColdPress),
        spread(Paper::Smooth),
    );
    assert!(smooth < cold && smooth < rough, "{rough} {cold} {smooth}");
}

#[test]
fn shipped_papers_are_the_generators_output() {
    for paper in Paper::ALL {
        let path = common::root().join(format!("assets/substrates/{}.png", paper.name()));
        let img = image::open(&path)
            .unwrap_or_else(|e| panic!("{}: {e}", path.display()))
            .into_luma16();
        assert!(img.width() >= 1024 && img.width() == img.height());
        let map = generate(paper, img.width(), 1);
        for (i, (file, generated)) in img.pixels().zip(&map.height).enumerate().step_by(61) {
            let expected = (generated.clamp(0.0, 1.0) * 65535.0).round() as u16;
            assert_eq!(
                file.0[0],
                expected,
                "{} texel {i}: regenerate with `cargo run --example generate_assets`",
                paper.name()
            );
        }
    }
}
