//! The crate's plain types as burn's: [`crate::Device`] as a burn device, a
//! [`crate::HostBatch`] as tensors, a [`crate::Network`] as a burn module and back.

use crate::batch::HostBatch;
use crate::device::Device;
use crate::engine::network::Network;
use crate::error::NativeError;

impl Device {
    /// burn's device for this device.
    pub fn burn(self) -> burn::tensor::Device {
        match self {
            Self::Cpu => burn::tensor::Device::flex(),
            #[cfg(feature = "wgpu")]
            Self::Wgpu => burn::tensor::Device::wgpu(burn::tensor::DeviceKind::DefaultDevice),
        }
    }
}

impl HostBatch {
    /// The batch as burn tensors on `device`: pilots `[B,2,P,N]`, offsets `[B,P,K]`,
    /// labels `[B,P,K]` (the `burn` cargo feature).
    pub fn to_tensors(
        &self,
        device: &burn::tensor::Device,
    ) -> (
        burn::tensor::Tensor<4>,
        burn::tensor::Tensor<3>,
        burn::tensor::Tensor<3, burn::tensor::Int>,
    ) {
        use burn::tensor::{Tensor, TensorData};
        let qs = self.query_shape();
        let pilots = Tensor::from_data(
            TensorData::new(self.pilots.clone(), self.pilots_shape),
            device,
        );
        let offsets = Tensor::from_data(TensorData::new(self.offsets.clone(), qs), device);
        let labels = Tensor::from_data(TensorData::new(self.labels.clone(), qs), device);
        (pilots, offsets, labels)
    }
}

impl<C: crate::BeamModelConfig> Network<C> {
    /// The burn model of this network on `device`.
    pub fn to_burn(&self, device: &burn::tensor::Device) -> C::Model {
        // Building the model draws its (overwritten) initial weights from burn's RNG:
        // under the lock, so that no other draw of this process is disturbed.
        super::rng::with_backend_seed(device, 0, || {
            super::NativeTrainable::with_net(self.config.init(device), &self.state)
        })
    }

    /// The network of a burn model (its weights and running statistics as they are now).
    pub fn from_burn(model: &C::Model) -> Result<Self, NativeError> {
        use super::BeamModel;
        Ok(Self {
            config: model.config().clone(),
            state: super::NativeTrainable::to_net(model)?,
        })
    }
}
