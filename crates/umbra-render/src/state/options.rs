//! `Option` requests (RI spec 3.2 §4.1.5, PRMan's options) that the renderer uses:
//! `Option "limits" "brickmemory" [KB]`, the brick cache's size, and `Option "limits"
//! "bucketsize" [w h]`, the buckets' size in pixels (whole numbers from 1 to 4096). Others are
//! ignored, as implementation-specific options are.

use umbra_rib::{Location, ParamList, ParamValue};

use super::SceneBuilder;

/// The largest bucket side `Option "limits" "bucketsize"` takes.
const MAX_BUCKET: f64 = 4096.0;

impl SceneBuilder {
    /// `Option name params`.
    pub(super) fn option_request(&mut self, name: &str, params: &ParamList, loc: &Location) {
        if name == "searchpath" {
            for p in params.iter() {
                if let (Some(kind), Some(v)) =
                    (umbra_rib::SearchKind::named(&p.name), params.get_string(&p.name))
                {
                    self.opts.searchpaths.set(kind, v);
                }
            }
        }
        for p in params {
            if let ("limits", "bucketsize") = (name, p.name.as_str()) {
                let v: Vec<f64> = match &p.values {
                    ParamValue::Ints(v) => v.iter().map(|&k| k as f64).collect(),
                    ParamValue::Floats(v) => v.iter().map(|&k| k as f64).collect(),
                    ParamValue::Strings(_) => Vec::new(),
                };
                let whole = |x: f64| x.fract() == 0.0 && (1.0..=MAX_BUCKET).contains(&x);
                match v[..] {
                    [w, h] if whole(w) && whole(h) => self.opts.bucket_size = [w as usize, h as usize],
                    _ => self.warn(
                        loc,
                        "Option \"limits\" \"bucketsize\" needs two whole numbers of pixels from 1 to 4096; ignored",
                    ),
                }
            }
            if let ("limits", "brickmemory") = (name, p.name.as_str()) {
                let kb = match &p.values {
                    ParamValue::Ints(v) => v.first().map(|&k| k as f64),
                    ParamValue::Floats(v) => v.first().map(|&k| k as f64),
                    ParamValue::Strings(_) => None,
                };
                match kb {
                    Some(k) if k.is_finite() && k >= 0.0 => self.opts.brickmemory_kb = k as usize,
                    _ => self.warn(
                        loc,
                        "Option \"limits\" \"brickmemory\" needs a size in KB ≥ 0; ignored",
                    ),
                }
            }
        }
    }
}
