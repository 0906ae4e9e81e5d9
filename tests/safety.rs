//! Fail-safe behaviour of real processes under bad input (issue #14).
