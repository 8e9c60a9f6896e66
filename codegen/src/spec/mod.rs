//! The robot spec (TOML) and its expression language. Work in progress.
