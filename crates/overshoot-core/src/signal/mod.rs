//! signal (placeholder)
