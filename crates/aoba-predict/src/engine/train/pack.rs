//! A network's weights as the model folder's burnpack file (`weights.bpk`), written and
//! read without burn: burn 0.22's container (the magic `NRUB`, format version 1, the
//! CBOR size, the CBOR metadata with each tensor's dtype, shape, data offsets and
//! parameter id, then each tensor's bytes at a 256-byte aligned offset of the data
//! section, which starts 256-aligned), with the tensor names, shapes and order burn's
//! record of the same model has (a BatchNorm's `gamma`, `beta`, `running_mean`,
//! `running_var`; a Linear's `weight [inputs][outputs]` and `bias`; a convolution's
//! `weight [out][in][1][k]`). The bytes equal burn-pack's for the same tensors and ids,
//! burn loads what this writes and this reads what burn writes (`tests.rs`).
//!
//! Parameter ids: burn stores a random id per parameter; this writes one derived from
//! the tensor's name, and ignores the ids it reads.

use super::net::{Bn, Lin, Net, NetState};
use crate::engine::files::ModelFileError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// `NRUB` read as a little-endian `u32`.
const MAGIC: u32 = 0x4255_524E;
/// The container version burn 0.22 writes.
const VERSION: u16 = 1;
/// Magic, version, metadata size.
const HEADER: usize = 10;
/// Alignment of the data section and of every tensor in it.
const ALIGN: usize = 256;
/// Nesting the metadata may have (burn's limit).
const MAX_DEPTH: usize = 128;

/// The CBOR metadata (burn-pack's layout: empty maps are left out).
#[derive(Serialize, Deserialize)]
struct Metadata {
    tensors: BTreeMap<String, Descriptor>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    metadata: BTreeMap<String, String>,
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    scalars: BTreeMap<String, ciborium::Value>,
}

/// One tensor's entry; `dtype` is burn's `DType` as serde writes it (`"F32"`).
#[derive(Serialize, Deserialize)]
struct Descriptor {
    dtype: ciborium::Value,
    shape: Vec<u64>,
    data_offsets: (u64, u64),
    #[serde(default, skip_serializing_if = "Option::is_none")]
    param_id: Option<u64>,
}

fn f32_dtype() -> ciborium::Value {
    ciborium::Value::Text("F32".into())
}

fn align(n: usize) -> usize {
    n.div_ceil(ALIGN) * ALIGN
}

/// Where a tensor's values live in a [`NetState`].
#[derive(Clone, Copy)]
enum Src {
    Param(usize),
    Mean(usize),
    Var(usize),
}

/// One tensor of the file.
struct Entry {
    name: String,
    shape: Vec<usize>,
    src: Src,
}

/// The tensors of `net`, in the order burn's record visits them.
fn entries(net: &Net) -> Vec<Entry> {
    let mut out = Vec::new();
    let mut put = |name: String, shape: Vec<usize>, src: Src| out.push(Entry { name, shape, src });
    let bn = |put: &mut dyn FnMut(String, Vec<usize>, Src), at: &str, b: &Bn| {
        let c = vec![b.channels];
        put(format!("{at}.gamma"), c.clone(), Src::Param(b.gamma));
        put(format!("{at}.beta"), c.clone(), Src::Param(b.beta));
        put(format!("{at}.running_mean"), c.clone(), Src::Mean(b.run));
        put(format!("{at}.running_var"), c, Src::Var(b.run));
    };
    let lin = |put: &mut dyn FnMut(String, Vec<usize>, Src), at: &str, l: &Lin| {
        put(
            format!("{at}.weight"),
            vec![l.inputs, l.outputs],
            Src::Param(l.w),
        );
        if let Some(b) = l.b {
            put(format!("{at}.bias"), vec![l.outputs], Src::Param(b));
        }
    };
    if let Some(b) = &net.input_bn {
        bn(&mut put, "extractor.input_norm", b);
    }
    for (i, c) in net.convs.iter().enumerate() {
        let w = vec![c.cout, c.cin, 1, c.k];
        put(format!("extractor.convs.{i}.weight"), w, Src::Param(c.w));
        if let Some(b) = c.b {
            put(
                format!("extractor.convs.{i}.bias"),
                vec![c.cout],
                Src::Param(b),
            );
        }
    }
    for (i, b) in net.convs.iter().filter_map(|c| c.bn.as_ref()).enumerate() {
        bn(&mut put, &format!("extractor.norms.{i}"), b);
    }
    if let Some(l) = &net.project {
        lin(&mut put, "extractor.project", l);
    }
    lin(&mut put, "lstm.gates", &net.lstm);
    if let Some(o) = &net.ode {
        lin(&mut put, "ode.inner", &o.inner);
        lin(&mut put, "ode.outer", &o.outer);
    }
    lin(&mut put, "head", &net.head);
    if let Some(l) = &net.skip {
        lin(&mut put, "skip", l);
    }
    if let Some(b) = &net.bump {
        lin(&mut put, "bump.shift", &b.shift);
        put("bump.log_kappa".into(), vec![1], Src::Param(b.log_kappa));
        put("bump.log_alpha".into(), vec![1], Src::Param(b.log_alpha));
        put("bump.gamma".into(), vec![1], Src::Param(b.gamma));
    }
    if let Some(a) = net.anchor {
        put("anchor".into(), vec![1], Src::Param(a));
    }
    out
}

/// A parameter id for the tensor `name` (FNV-1a of the name, mixed).
fn id_of(name: &str) -> u64 {
    let h = name.bytes().fold(0xcbf2_9ce4_8422_2325u64, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    });
    crate::rng::mix64(h)
}

fn bad(message: String) -> ModelFileError {
    ModelFileError::Record(message)
}

impl NetState {
    fn values(&self, src: Src) -> &[f32] {
        match src {
            Src::Param(s) => self.params.get(s),
            Src::Mean(r) => &self.running[r].mean,
            Src::Var(r) => &self.running[r].var,
        }
    }

    fn values_mut(&mut self, src: Src) -> &mut [f32] {
        match src {
            Src::Param(s) => self.params.get_mut(s),
            Src::Mean(r) => &mut self.running[r].mean,
            Src::Var(r) => &mut self.running[r].var,
        }
    }

    /// Each tensor of the file in the order written: name, shape, values, parameter id.
    pub(crate) fn burnpack_tensors(&self) -> Vec<(String, Vec<usize>, Vec<f32>, u64)> {
        entries(&self.net)
            .into_iter()
            .map(|e| {
                let id = id_of(&e.name);
                (e.name, e.shape, self.values(e.src).to_vec(), id)
            })
            .collect()
    }

    /// The weights and running statistics as burnpack bytes (what burn's record of the
    /// same model holds).
    pub(crate) fn to_burnpack(&self) -> Result<Vec<u8>, ModelFileError> {
        let entries = entries(&self.net);
        let mut tensors = BTreeMap::new();
        let mut at = 0usize;
        let mut starts = Vec::with_capacity(entries.len());
        for e in &entries {
            let start = align(at);
            let end = start + 4 * self.values(e.src).len();
            tensors.insert(
                e.name.clone(),
                Descriptor {
                    dtype: f32_dtype(),
                    shape: e.shape.iter().map(|&d| d as u64).collect(),
                    data_offsets: (start as u64, end as u64),
                    param_id: Some(id_of(&e.name)),
                },
            );
            starts.push(start);
            at = end;
        }
        let meta = Metadata {
            tensors,
            metadata: BTreeMap::new(),
            scalars: BTreeMap::new(),
        };
        let mut cbor = Vec::new();
        ciborium::ser::into_writer(&meta, &mut cbor)
            .map_err(|e| bad(format!("writing burnpack metadata: {e}")))?;
        let data_start = align(HEADER + cbor.len());
        let mut out = Vec::with_capacity(data_start + at);
        out.extend_from_slice(&MAGIC.to_le_bytes());
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&(cbor.len() as u32).to_le_bytes());
        out.extend_from_slice(&cbor);
        for (e, start) in entries.iter().zip(starts) {
            out.resize(data_start + start, 0);
            for v in self.values(e.src) {
                out.extend_from_slice(&v.to_le_bytes());
            }
        }
        Ok(out)
    }

    /// Replaces the weights and running statistics with those of the burnpack `bytes`.
    /// The file must hold exactly this network's tensors, each `F32` with its shape and
    /// finite values; the error names the first tensor that is not. `self` is unchanged
    /// on error.
    pub(crate) fn load_burnpack(&mut self, bytes: Vec<u8>) -> Result<(), ModelFileError> {
        let not_burnpack = |why: &str| bad(format!("not a burnpack file: {why}"));
        if bytes.len() < HEADER {
            return Err(not_burnpack("shorter than its header"));
        }
        let word = |i: usize| [bytes[i], bytes[i + 1], bytes[i + 2], bytes[i + 3]];
        if u32::from_le_bytes(word(0)) != MAGIC {
            return Err(not_burnpack("no `NRUB` magic"));
        }
        let version = u16::from_le_bytes([bytes[4], bytes[5]]);
        if version != VERSION {
            return Err(not_burnpack(&format!(
                "container version {version}, this reads {VERSION}"
            )));
        }
        let size = u32::from_le_bytes(word(6)) as usize;
        let meta_end = HEADER
            .checked_add(size)
            .filter(|&e| e <= bytes.len())
            .ok_or_else(|| not_burnpack("metadata runs past the end"))?;
        let meta: Metadata =
            ciborium::de::from_reader_with_recursion_limit(&bytes[HEADER..meta_end], MAX_DEPTH)
                .map_err(|e| not_burnpack(&format!("metadata: {e}")))?;
        let data_start = align(meta_end);
        let mut found = meta.tensors;
        let mut next = self.clone();
        for e in entries(&self.net) {
            let t = found
                .remove(&e.name)
                .ok_or_else(|| bad(format!("tensor `{}` is missing", e.name)))?;
            if t.dtype != f32_dtype() {
                return Err(bad(format!(
                    "tensor `{}` is {:?}, expected F32",
                    e.name, t.dtype
                )));
            }
            let want: Vec<u64> = e.shape.iter().map(|&d| d as u64).collect();
            if t.shape != want {
                return Err(bad(format!(
                    "tensor `{}` has shape {:?}, the configuration needs {:?}",
                    e.name, t.shape, e.shape
                )));
            }
            let (start, end) = t.data_offsets;
            let out = next.values_mut(e.src);
            let data = usize::try_from(start)
                .ok()
                .zip(usize::try_from(end).ok())
                .filter(|&(s, e)| s <= e && e - s == 4 * out.len())
                .and_then(|(s, e)| bytes.get(data_start + s..data_start + e))
                .ok_or_else(|| {
                    bad(format!(
                        "tensor `{}`: bytes {start}..{end} of the data section are not its {} \
                         values in this file of {} bytes",
                        e.name,
                        out.len(),
                        bytes.len()
                    ))
                })?;
            for (i, (o, c)) in out.iter_mut().zip(data.chunks_exact(4)).enumerate() {
                let v = f32::from_le_bytes([c[0], c[1], c[2], c[3]]);
                if !v.is_finite() {
                    return Err(bad(format!(
                        "tensor `{}` holds {v} at element {i}: the weights are damaged",
                        e.name
                    )));
                }
                *o = v;
            }
        }
        if let Some(name) = found.keys().next() {
            return Err(bad(format!(
                "tensor `{name}` is not part of this model's configuration"
            )));
        }
        *self = next;
        Ok(())
    }
}
