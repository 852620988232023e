//! Steady solvers (placeholder).
