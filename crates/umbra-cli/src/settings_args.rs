//! The query settings as command-line options, made from `OcclusionSettings::SETTINGS` (each
//! setting's name, other names, value syntax and help) with the defaults of the queries that
//! take them, and set through `OcclusionSettings::set`, which checks every value.

use crate::args::opt;
use anyhow::{anyhow, Result};
use clap::{ArgMatches, Command};
use umbra_engine::{OcclusionSettings, SettingValue};
use umbra_input::Query;

/// `cmd` with one option per setting (but those in `except`), each help ending with its default
/// for each of `queries` (`default 0; colorbleeding 1` where they differ).
pub fn with_settings(mut cmd: Command, queries: &[Query], except: &[&str]) -> Command {
    for s in OcclusionSettings::SETTINGS {
        if except.contains(&s.name) {
            continue;
        }
        let text = |q: &Query| q.defaults().value_text(s.name).unwrap_or_default();
        let same = queries.windows(2).all(|w| text(&w[0]) == text(&w[1]));
        let default = match queries.first() {
            Some(q) if same => format!("default {}", text(q)),
            _ => queries
                .iter()
                .map(|q| format!("{} {}", q.name(), text(q)))
                .collect::<Vec<_>>()
                .join(", "),
        };
        cmd = cmd
            .arg(opt(s.name, s.syntax, format!("{} ({default})", s.help)).aliases(s.aliases.iter().copied()));
    }
    cmd
}

/// The defaults of `query` with every setting that `m` gives set through the door; an error
/// names the option and the value.
pub fn settings(m: &ArgMatches, query: Query) -> Result<OcclusionSettings> {
    settings_on(m, query.defaults())
}

/// `base` with every setting that `m` gives set through the door.
pub fn settings_on(m: &ArgMatches, base: OcclusionSettings) -> Result<OcclusionSettings> {
    let mut out = base;
    for s in OcclusionSettings::SETTINGS {
        if let Some(v) = m.try_get_one::<String>(s.name).ok().flatten() {
            out.set(s.name, SettingValue::Text(v))
                .map_err(|e| anyhow!("option -{}: {}", s.name, e.message))?;
        }
    }
    Ok(out)
}
