//! The human model: de Leva anthropometry ([`anthropometry`]), the URDF generator ([`generator`])
//! and subject profiles with impairments ([`profile`]).

pub mod anthropometry;
pub mod generator;
pub mod profile;
