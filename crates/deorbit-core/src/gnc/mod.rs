//! gnc (in progress).
