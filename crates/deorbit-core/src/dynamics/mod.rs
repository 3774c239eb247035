//! dynamics (in progress).
