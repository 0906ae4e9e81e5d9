//! Placeholder: filled in by the adversarial suite.
