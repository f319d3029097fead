//! `umbra render FILE.rib...`: runs the frames of each RIB file (bake passes write the point
//! clouds their shaders name, relative to the current directory). Parser diagnostics are
//! printed as `file:line:col: error|warning: message`; any parse error makes the exit status 1
//! (after the frames have run, as RenderMan carries on past a bad request).

use anyhow::{bail, Result};
use umbra_render::{render_file, RenderSettings};

pub fn run(args: &[String]) -> Result<()> {
    if args.is_empty() || args.iter().any(|a| a == "-h" || a == "--help") {
        bail!("usage: umbra render FILE.rib...");
    }
    let settings = RenderSettings::default();
    let mut errors = 0usize;
    for path in args {
        let report = render_file(path, &settings)?;
        eprint!("{}", report.parse);
        for w in &report.warnings {
            eprintln!("{w}");
        }
        errors += report.parse.errors.len();
        for f in &report.frames {
            let frame = f.frame.map_or(String::new(), |n| format!(" {n}"));
            for note in &f.notes {
                eprintln!("{path}: frame{frame}: note: {note}");
            }
            for o in &f.outputs {
                let rate = o.points as f64 / f.seconds.max(1e-9);
                println!(
                    "{path}: frame{frame}: wrote {} ({} points, total area {:.6}) in {:.2} s ({:.0} points/s)",
                    o.path.display(),
                    o.points,
                    o.total_area,
                    f.seconds,
                    rate
                );
            }
        }
    }
    if errors > 0 {
        bail!("{errors} error(s) in the RIB input");
    }
    Ok(())
}
