//! spacecraft (in progress).
