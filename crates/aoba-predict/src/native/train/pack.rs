//! A network's weights as the model folder's burnpack file (`weights.bpk`), written and
//! read without burn's modules: through `burn-pack`, burn's own format crate, with the
//! tensor names, shapes and order burn's record of the same model has (a BatchNorm's
//! `gamma`, `beta`, `running_mean`, `running_var`; a Linear's `weight [inputs][outputs]`
//! and `bias`; a convolution's `weight [out][in][1][k]`), so burn loads what this writes
//! and this reads what burn writes (`tests.rs`).
//!
//! Parameter ids: burn stores a random id per parameter; this writes one derived from
//! the tensor's name, and ignores the ids it reads.

use super::net::{Bn, Lin, Net, NetState};
use crate::files::ModelFileError;
use burn_pack::{Bytes, DType, Reader, Tensor, Writer};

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

    /// The weights and running statistics as burnpack bytes (what burn's record of the
    /// same model holds).
    pub(crate) fn to_burnpack(&self) -> Result<Vec<u8>, ModelFileError> {
        let tensors = entries(&self.net)
            .into_iter()
            .map(|e| {
                let bytes = Bytes::from_elems(self.values(e.src).to_vec());
                let id = Some(id_of(&e.name));
                Tensor::new(e.name, DType::F32, e.shape, id, bytes)
            })
            .collect();
        let bytes = Writer::new(tensors)
            .into_bytes()
            .map_err(|e| bad(format!("writing burnpack: {e}")))?;
        Ok(bytes.to_vec())
    }

    /// Replaces the weights and running statistics with those of the burnpack `bytes`.
    /// The file must hold exactly this network's tensors, each `F32` with its shape and
    /// finite values; the error names the first tensor that is not. `self` is unchanged
    /// on error.
    pub(crate) fn load_burnpack(&mut self, bytes: Vec<u8>) -> Result<(), ModelFileError> {
        let reader = Reader::from_bytes(Bytes::from_bytes_vec(bytes))
            .map_err(|e| bad(format!("not a burnpack file: {e}")))?;
        let mut found: std::collections::BTreeMap<String, Tensor> = reader
            .into_tensors()
            .map_err(|e| bad(format!("burnpack tensors: {e}")))?
            .into_iter()
            .map(|t| (t.name.clone(), t))
            .collect();
        let mut next = self.clone();
        for e in entries(&self.net) {
            let t = found
                .remove(&e.name)
                .ok_or_else(|| bad(format!("tensor `{}` is missing", e.name)))?;
            if t.dtype != DType::F32 {
                return Err(bad(format!(
                    "tensor `{}` is {:?}, expected F32",
                    e.name, t.dtype
                )));
            }
            if t.shape.as_slice() != e.shape.as_slice() {
                return Err(bad(format!(
                    "tensor `{}` has shape {:?}, the configuration needs {:?}",
                    e.name,
                    t.shape.as_slice(),
                    e.shape
                )));
            }
            let (_, _, _, _, data) = t
                .into_parts()
                .map_err(|err| bad(format!("tensor `{}`: {err}", e.name)))?;
            let out = next.values_mut(e.src);
            if data.len() != 4 * out.len() {
                return Err(bad(format!(
                    "tensor `{}` holds {} bytes, expected {}",
                    e.name,
                    data.len(),
                    4 * out.len()
                )));
            }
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
