//! The baseline a user of this field picks instead of point-based occlusion: **Embree** (Intel's
//! ray tracing kernels, version 3, through the `embree` crate over the system's `libembree3`)
//! ray tracing the triangle mesh itself.
//!
//! The estimator is the one of umbra's own tracers (`umbra_engine::sampling::estimate_occlusion`:
//! stratified, cosine-weighted directions, `occ = (1/π) ∫ V(ω) cos θ dω`), so that the two tracers
//! differ only in who finds the hits. Rays start at the receiver moved `bias` along its normal
//! and ignore hits nearer than `10⁻⁵ ·` the scene's size (Embree's `tnear`); triangles are
//! two-sided (Embree's default build has no back-face culling) and nothing else is special: a
//! receiver touching another surface sees it as the rays do. Each ray is one `rtcOccluded1` in
//! an incoherent context (a scene built at high quality), on rayon's threads.
//!
//! Built only with the bench crate's `embree` feature (`scripts/install-embree.sh` installs the
//! library); [`AVAILABLE`] says whether this build has it.

/// Whether this build can ray trace with Embree.
pub const AVAILABLE: bool = cfg!(feature = "embree");

/// How to get the Embree rows in a build without them.
pub const HOW_TO_GET: &str = "the Embree rows need the `embree` feature: scripts/install-embree.sh, then \
     cargo run --release --features embree -- bench …";

#[cfg(feature = "embree")]
pub use imp::EmbreeScene;

#[cfg(feature = "embree")]
mod imp {
    use anyhow::{bail, Result};
    use embree::sys;
    use glam::Vec3;
    use umbra_engine::sampling::estimate_occlusion;
    use umbra_engine::{OcclusionResult, OcclusionSettings, OcclusionTracer, Receiver};

    /// A committed Embree scene of one triangle mesh.
    pub struct EmbreeScene {
        device: sys::RTCDevice,
        scene: sys::RTCScene,
        tnear: f32,
        triangles: usize,
    }

    // Embree's committed scenes are safe to query from any number of threads at once (its API
    // documentation: "rtcIntersect/rtcOccluded … can be called from multiple threads").
    unsafe impl Send for EmbreeScene {}
    unsafe impl Sync for EmbreeScene {}

    impl EmbreeScene {
        /// The scene of `triangles` (indices into `positions`, any winding).
        pub fn build(positions: &[[f32; 3]], triangles: &[[u32; 3]]) -> Result<EmbreeScene> {
            if triangles.is_empty() {
                bail!("Embree: no triangles");
            }
            let size = positions
                .iter()
                .flat_map(|p| p.iter().map(|c| c.abs()))
                .fold(0.0f32, f32::max)
                .max(1e-30);
            // SAFETY: plain Embree 3 API calls on objects this function creates; the buffers
            // are allocated by Embree with the sizes and strides given, and filled in bounds.
            unsafe {
                let device = sys::rtcNewDevice(std::ptr::null());
                if device.is_null() {
                    bail!("Embree: rtcNewDevice failed");
                }
                let scene = sys::rtcNewScene(device);
                sys::rtcSetSceneBuildQuality(scene, sys::RTCBuildQuality::HIGH);
                let geom = sys::rtcNewGeometry(device, sys::RTCGeometryType::TRIANGLE);
                let v = sys::rtcSetNewGeometryBuffer(
                    geom,
                    sys::RTCBufferType::VERTEX,
                    0,
                    sys::RTCFormat::FLOAT3,
                    12,
                    positions.len(),
                ) as *mut [f32; 3];
                std::ptr::copy_nonoverlapping(positions.as_ptr(), v, positions.len());
                let t = sys::rtcSetNewGeometryBuffer(
                    geom,
                    sys::RTCBufferType::INDEX,
                    0,
                    sys::RTCFormat::UINT3,
                    12,
                    triangles.len(),
                ) as *mut [u32; 3];
                std::ptr::copy_nonoverlapping(triangles.as_ptr(), t, triangles.len());
                sys::rtcCommitGeometry(geom);
                sys::rtcAttachGeometry(scene, geom);
                sys::rtcReleaseGeometry(geom);
                sys::rtcCommitScene(scene);
                Ok(EmbreeScene {
                    device,
                    scene,
                    tnear: 1e-5 * size,
                    triangles: triangles.len(),
                })
            }
        }

        /// Triangles in the scene.
        pub fn len(&self) -> usize {
            self.triangles
        }

        pub fn is_empty(&self) -> bool {
            self.triangles == 0
        }

        /// Whether the ray from `o` along `d` meets a triangle within (tnear, tmax).
        #[inline]
        fn occluded(&self, o: Vec3, d: Vec3, tmax: f32) -> bool {
            let mut ray = sys::RTCRay {
                org_x: o.x,
                org_y: o.y,
                org_z: o.z,
                tnear: self.tnear,
                dir_x: d.x,
                dir_y: d.y,
                dir_z: d.z,
                time: 0.0,
                tfar: tmax.min(f32::MAX),
                mask: u32::MAX,
                id: 0,
                flags: 0,
            };
            let mut ctx = embree::IntersectContext::incoherent();
            // SAFETY: a committed scene, a valid context and ray.
            unsafe { sys::rtcOccluded1(self.scene, &mut ctx, &mut ray) };
            ray.tfar == f32::NEG_INFINITY
        }
    }

    impl OcclusionTracer for EmbreeScene {
        fn raytrace_occlusion(&self, r: &Receiver, s: &OcclusionSettings, rays: u32) -> OcclusionResult {
            let n = r.normal.normalize_or(Vec3::Z);
            let o = r.position + s.bias * n;
            // Occlusion rays report no distance: with a falloff the distance is needed, which
            // the bench never asks of Embree (it measures falloff 0).
            estimate_occlusion(r, s, rays, |d, tmax, _closest| {
                self.occluded(o, d, tmax).then_some(tmax)
            })
        }
    }

    impl Drop for EmbreeScene {
        fn drop(&mut self) {
            // SAFETY: releasing what `build` created, once.
            unsafe {
                sys::rtcReleaseScene(self.scene);
                sys::rtcReleaseDevice(self.device);
            }
        }
    }

    #[cfg(test)]
    mod tests {
        use super::*;

        #[test]
        fn a_point_under_a_square_gets_its_form_factor() {
            // A receiver at the origin facing +z under the square [−1, 1]² at height 1, as
            // Embree and umbra's own triangle tracer see it.
            let p = [
                [-1.0, -1.0, 1.0],
                [1.0, -1.0, 1.0],
                [1.0, 1.0, 1.0],
                [-1.0, 1.0, 1.0],
            ];
            let t = [[0, 1, 2], [0, 2, 3]];
            let e = EmbreeScene::build(&p, &t).unwrap();
            let m = umbra_engine::MeshBvh::build(&p, &t).unwrap();
            let r = Receiver {
                position: Vec3::ZERO,
                normal: Vec3::Z,
                radius: 0.0,
                skip: Receiver::NO_SKIP,
                seed: 3,
                flipped: false,
            };
            // Two-sided, as the bench traces (the square faces away from the receiver).
            let s = OcclusionSettings {
                hitsides: umbra_engine::HitSides::Both,
                ..OcclusionSettings::default()
            };
            let a = e.raytrace_occlusion(&r, &s, 4096).occlusion;
            let b = m.raytrace_occlusion(&r, &s, 4096).occlusion;
            // The same rays: identical up to hits exactly on the shared edge.
            assert!((a - b).abs() < 1e-3, "{a} {b}");
            // The form factor: four unit squares seen from below a corner at distance 1, each
            // (1/2π)·2·(1/√2)·atan(1/√2); together 0.5541.
            let ff = 4.0 / std::f32::consts::PI * (0.5f32.sqrt() * (0.5f32.sqrt()).atan());
            assert!((a - ff).abs() < 0.01, "{a} against {ff}");
        }
    }
}
