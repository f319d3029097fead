//! `Option` requests (RI spec 3.2 §4.1.5, PRMan's options) that the renderer uses:
//! `Option "limits" "brickmemory" [KB]`, the brick cache's size. Others are ignored, as
//! implementation-specific options are.

use umbra_rib::{Location, ParamList, ParamValue};

use super::SceneBuilder;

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
