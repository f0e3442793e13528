//! Unit tests of `environment.rs`.
