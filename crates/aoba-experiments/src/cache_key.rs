//! The key of `reproduce`'s caches: a data set or model is reused only when
//! everything that shaped it is the same. The key covers the channel source
//! ([`aoba_channel::PathSource::fingerprint`]: ray-traced scene content,
//! transmitter and tracer settings, or the DeepMIMO paths as loaded), the user
//! grid, and what the caller adds (a data-set spec, a training plan's sets).

use crate::setting::Setting;
use serde::Serialize;

/// Eight hex digits (CRC-32) of the setting and `what`, for file and folder names.
pub fn cache_key(setting: &Setting, what: &impl Serialize) -> String {
    let text = serde_json::to_vec(&serde_json::json!({
        "source": setting.source.fingerprint(),
        "grid": setting.grid,
        "what": what,
    }))
    .expect("cache key parts serialise");
    format!("{:08x}", crc32fast::hash(&text))
}
