//! `ptfilter -filter colorbleeding`: irradiance from the source disks' `_radiosity` (and, with
//! `-environmentmap`, environment illumination), with `-bounces n` iterated at the source points
//! (needs `Cs`). Point-based by default (the octree and the per-node radiosity projection of
//! `umbra_engine`, `-clamp` default 1, `-sortbleeding`), ray traced with `-raytrace n`. Writes
//! the positions' points with `_indirectdiffuse`, `_occlusion`, and with `-envdirs 1`
//! `_environmentdir`, with an environment map `_environmentcolor`.

use super::ptfilter_args::PtfilterArgs;
use super::ptfilter_io::{positions, set_occlusion, set_vec3, write_output, Done, Positions};
use crate::progress;
use anyhow::Result;
use glam::Vec3;
use std::time::Instant;
use umbra_engine::{BleedingResult, EnvironmentMap, Octree, RadiosityTree, Receiver};
use umbra_input::{colors, load_environment, receivers, SourceDisks};
use umbra_pointcloud::ChannelType;

/// The method: the ray tracer with n rays, or the point-based octree.
enum Method {
    Rays { bvh: umbra_engine::DiskBvh, rays: u32 },
    Points(Octree),
}

impl Method {
    /// Colour bleeding at `recv` from disks of radiosity `b`.
    fn bleed(
        &self,
        b: &[Vec3],
        env: Option<&EnvironmentMap>,
        recv: &[Receiver],
        s: &umbra_engine::OcclusionSettings,
        tick: &(dyn Fn(usize) + Sync),
    ) -> Result<Vec<BleedingResult>> {
        Ok(match self {
            Method::Rays { bvh, rays } => {
                umbra_engine::raytrace_bleeding_batch(Some(bvh), b, env, recv, s, *rays, tick)
            }
            Method::Points(octree) => {
                let rad = RadiosityTree::new(octree, b)?;
                umbra_engine::bleeding_batch(octree, &rad, env, recv, s, tick)
            }
        })
    }
}

pub fn run(a: &PtfilterArgs) -> Result<()> {
    let t0 = Instant::now();
    let env = a.environmentmap.as_deref().map(load_environment).transpose()?;
    let sources = umbra_pointcloud::read_clouds(&a.sources)?;
    let src_name = a.sources.join(", ");
    let disks = SourceDisks::from_cloud(&sources, &src_name)?;
    let b0 = colors(
        &sources,
        "_radiosity",
        &src_name,
        "colour bleeding needs the disks' radiosity",
    )?;
    let cs = if a.bounces > 1 {
        colors(&sources, "Cs", &src_name, "-bounces needs the disks' albedo")?
    } else {
        Vec::new()
    };
    let method = match a.raytrace {
        Some(rays) => Method::Rays {
            bvh: disks.bvh()?,
            rays,
        },
        None => Method::Points(Octree::build(&disks.disks(), &Default::default())?),
    };
    let s = &a.settings;

    let radiosity = if a.bounces > 1 {
        let src_recv: Vec<Receiver> = receivers(&sources, &src_name, true)?;
        let mut failed = None;
        let b = umbra_engine::bounce_radiosity(&b0, &cs, a.bounces, |b| {
            match method.bleed(b, None, &src_recv, s, &|_| {}) {
                Ok(r) => r.iter().map(|r| r.irradiance).collect(),
                Err(e) => {
                    failed.get_or_insert(e);
                    b.to_vec()
                }
            }
        });
        if let Some(e) = failed {
            return Err(e);
        }
        b
    } else {
        b0
    };
    let Positions {
        cloud: mut positions,
        receivers: recv,
        shard,
    } = positions(a, sources, src_name)?;

    let label = match method {
        Method::Rays { .. } => "ray tracing",
        Method::Points(_) => "colour bleeding",
    };
    let pb = progress::bar(recv.len(), label, a.progress);
    let t1 = Instant::now();
    let tick = |done: usize| pb.set_position(done as u64);
    let res = method.bleed(&radiosity, env.as_ref(), &recv, s, &tick)?;
    pb.finish_and_clear();
    let secs = t1.elapsed().as_secs_f64();

    set_vec3(
        &mut positions,
        "_indirectdiffuse",
        ChannelType::Color,
        res.iter().map(|r| r.irradiance),
    );
    let occlusion: Vec<f32> = res.iter().map(|r| r.occlusion).collect();
    let envdirs = s.envdirs.then(|| res.iter().map(|r| r.envdir).collect());
    set_occlusion(&mut positions, &occlusion, envdirs);
    if env.is_some() {
        set_vec3(
            &mut positions,
            "_environmentcolor",
            ChannelType::Color,
            res.iter().map(|r| r.envcolor),
        );
    }
    write_output(a, &positions, &shard)?;
    Done {
        what: "colour bleeding",
        receivers: recv.len(),
        disks: disks.len(),
        seconds: secs,
        setup_seconds: t0.elapsed().as_secs_f64() - secs,
        output: &a.output,
    }
    .report();
    Ok(())
}
