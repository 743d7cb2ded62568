//! The integration tests of the applications, one module per application, in one test binary.

mod keyframes;
mod keyframes_at;
mod robotics;
