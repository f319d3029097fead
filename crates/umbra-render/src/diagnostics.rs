//! Renderer warnings, each reported once however often its cause recurs (an unknown shader
//! parameter on every primitive that uses the shader, say), and the errors that the frame was
//! rendered past (a texture or point cloud that cannot be read), counted so that the command
//! can fail at the end.

use std::collections::HashSet;

use umbra_rib::ParamLookup;

/// Warnings reported once each.
#[derive(Clone, Debug, Default)]
pub struct Diagnostics {
    seen: HashSet<String>,
    /// The messages in the order first reported.
    pub messages: Vec<String>,
    /// How many of them are errors.
    pub errors: usize,
}

impl Diagnostics {
    /// Records `msg` unless `key` was reported before.
    pub fn once(&mut self, key: impl Into<String>, msg: impl Into<String>) {
        if self.seen.insert(key.into()) {
            self.messages.push(msg.into());
        }
    }

    /// Records the error `msg` unless `key` was reported before.
    pub fn error_once(&mut self, key: impl Into<String>, msg: impl Into<String>) {
        if self.seen.insert(key.into()) {
            self.messages.push(msg.into());
            self.errors += 1;
        }
    }

    /// Reports, once each, the parameters of `p` that nothing read: those of the `what`
    /// (`shader`, `light`) called `name`.
    pub fn unread(&mut self, what: &str, name: &str, p: &ParamLookup) {
        for q in p.unused() {
            self.once(
                format!("param:{name}:{}", q.name),
                format!(
                    "{}: warning: {what} \"{name}\": unknown parameter \"{}\" ignored",
                    q.loc, q.name
                ),
            );
        }
    }
}
