//! Helpers shared by the bench's diagnostic examples.

/// The environment variable `name` parsed, or `default` where it is unset or does not parse.
pub fn env<T: std::str::FromStr>(name: &str, default: T) -> T {
    std::env::var(name)
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(default)
}
