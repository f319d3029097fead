//! The demo's baked flows, the application note's commands after the bake passes: the simple
//! scene's `ptfilter -filter occlusion` → `brickmake` → a render with `bakedocclusion`, and the
//! Cornell box's `ptfilter -filter colorbleeding` → `brickmake` → a render with `bakedcolor`.
//! Each is timed beside the direct point-based render of the same view, and their images
//! compared: the mean absolute difference of RGB over the pixels either covers.

use anyhow::{Context, Result};
use std::path::Path;
use std::time::Instant;
use umbra_input::examples::examples_dir;

/// One flow: the `ptfilter` options, its input and output, the brick map, the baked scene and
/// the direct render's image.
struct Flow {
    ptfilter: &'static [&'static str],
    source: &'static str,
    filtered: &'static str,
    map: &'static str,
    rib: &'static str,
    direct: &'static str,
    direct_rib: &'static str,
}

const FLOWS: [Flow; 2] = [
    Flow {
        ptfilter: &["-filter", "occlusion", "-maxsolidangle", "0.05"],
        source: "simple_areas.ptc",
        filtered: "simple_occl.ptc",
        map: "simple_occl.bkm",
        rib: "simple_bakedocclusion.rib",
        direct: "simple_b.tif",
        direct_rib: "simple_occlusion.rib",
    },
    Flow {
        ptfilter: &["-filter", "colorbleeding", "-clamp", "1", "-maxsolidangle", "0.1"],
        source: "cornell_radio.ptc",
        filtered: "cornell_bleed.ptc",
        map: "cornell_bleed.bkm",
        rib: "cornell_bakedcolor.rib",
        direct: "cornell_b.tif",
        direct_rib: "cornell_colorbleeding.rib",
    },
];

/// The mean absolute difference of RGB between `a` and `b` over the pixels that either covers
/// (alpha > 0), and how many those are.
pub fn covered_mad(a: &umbra_image::Image, b: &umbra_image::Image) -> (f64, usize) {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for y in 0..a.height.min(b.height) {
        for x in 0..a.width.min(b.width) {
            let (pa, pb) = (a.pixel(x, y), b.pixel(x, y));
            let alpha = |p: &[f32]| p.get(3).copied().unwrap_or(1.0);
            if alpha(pa) > 0.0 || alpha(pb) > 0.0 {
                sum += (0..3).map(|k| (pa[k] - pb[k]).abs() as f64).sum::<f64>() / 3.0;
                n += 1;
            }
        }
    }
    (sum / n.max(1) as f64, n)
}

fn run_command(words: Vec<String>) -> Result<f64> {
    let t = Instant::now();
    super::run(&words).with_context(|| words.join(" "))?;
    Ok(t.elapsed().as_secs_f64())
}

/// Runs the flows in `out` (where the demo's bake passes and direct renders wrote their files),
/// printing a table of times and differences; `direct_s` gives the direct renders' times.
pub fn run(
    out: &Path,
    settings: &umbra_render::RenderSettings,
    direct_s: &dyn Fn(&str) -> Option<f64>,
) -> Result<()> {
    println!(
        "\n{:<28} {:>10} {:>11} {:>9} {:>10} {:>10}  brick map",
        "baked flow", "ptfilter s", "brickmake s", "render s", "direct s", "MAD"
    );
    for f in &FLOWS {
        let at = |name: &str| out.join(name).display().to_string();
        let mut words: Vec<String> = ["umbra", "ptfilter"].iter().map(|s| s.to_string()).collect();
        words.extend(f.ptfilter.iter().map(|s| s.to_string()));
        words.extend(["-progress".into(), "0".into(), at(f.source), at(f.filtered)]);
        let ptfilter_s = run_command(words)?;
        let brickmake_s = run_command(vec![
            "umbra".into(),
            "brickmake".into(),
            at(f.filtered),
            at(f.map),
        ])?;
        let rib = examples_dir().join("scenes").join(f.rib);
        let t = Instant::now();
        let report = umbra_render::render_file(&rib, settings)?;
        let render_s = t.elapsed().as_secs_f64();
        let image = report
            .frames
            .iter()
            .flat_map(|fr| fr.image.iter().flat_map(|i| &i.outputs))
            .next()
            .with_context(|| format!("{}: wrote no image", rib.display()))?;
        let baked = umbra_image::read_image(&image.path)?;
        umbra_image::write_image(image.path.with_extension("png"), &baked)?;
        let direct = umbra_image::read_image(out.join(f.direct))?;
        let (mad, _) = covered_mad(&baked, &direct);
        let size = std::fs::metadata(out.join(f.map)).map(|m| m.len()).unwrap_or(0);
        let direct_time = direct_s(f.direct_rib).map_or("-".to_string(), |s| format!("{s:.2}"));
        println!(
            "{:<28} {ptfilter_s:>10.2} {brickmake_s:>11.2} {render_s:>9.2} {direct_time:>10} {mad:>10.4}  {} ({size} bytes)",
            f.rib, f.map
        );
    }
    Ok(())
}
