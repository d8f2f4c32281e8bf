//! Where the burn engine trains: the CPU or, in builds with the `wgpu` cargo feature, a
//! GPU through burn's wgpu backend. The native engine always runs on the CPU.

use crate::error::DeviceError;

/// A training device.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum Device {
    /// The CPU (burn's `flex` backend for the burn engine).
    #[default]
    Cpu,
    /// The default GPU adapter through burn's wgpu backend.
    #[cfg(feature = "wgpu")]
    Wgpu,
}

impl Device {
    /// The device called `name`: `cpu` (or `flex`), or `wgpu` (only in builds with the
    /// `wgpu` cargo feature; the error says how to get one).
    pub fn named(name: &str) -> Result<Self, DeviceError> {
        match name {
            "cpu" | "flex" => Ok(Self::Cpu),
            #[cfg(feature = "wgpu")]
            "wgpu" => Ok(Self::Wgpu),
            #[cfg(not(feature = "wgpu"))]
            "wgpu" => Err(DeviceError::NoWgpu),
            other => Err(DeviceError::Unknown(other.to_string())),
        }
    }

    /// Whether this is the CPU.
    pub fn is_cpu(self) -> bool {
        self == Self::Cpu
    }
}
