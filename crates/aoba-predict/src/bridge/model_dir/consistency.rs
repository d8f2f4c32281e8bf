//! Whether a model folder's `protocol.json` describes the model of its
//! `config.json`, checked when the folder loads: the input channels of the
//! view's encoding, and the recipe's view and refinements, against the model.
//! A `protocol.json` copied from another model (another `--preset`) is refused
//! there, naming both files, instead of failing at the first period.

use super::{AnyModel, ProtocolFile, PROTOCOL_FILE};
use crate::bridge::view::PilotEncoding;
use crate::engine::files::ModelFileError;
use std::path::Path;

/// The encoding with `channels` input channels per beam, by its flag name.
fn encoding_of(channels: usize) -> &'static str {
    [
        PilotEncoding::ReIm,
        PilotEncoding::Power,
        PilotEncoding::Physics,
    ]
    .into_iter()
    .find(|e| e.channels() == channels)
    .map_or("none of re-im, power, physics", |e| match e {
        PilotEncoding::ReIm => "re-im",
        PilotEncoding::Power => "power",
        PilotEncoding::Physics => "physics",
    })
}

/// The name of `e` as `--encoding` takes it.
fn name(e: PilotEncoding) -> &'static str {
    encoding_of(e.channels())
}

/// Checks that `protocol` (read from `dir/protocol.json`) describes `model`
/// (read from `dir/config.json`); the error names `protocol.json`, each
/// disagreeing setting with both values, and what to do.
pub(super) fn check(
    dir: &Path,
    protocol: &ProtocolFile,
    model: &AnyModel,
) -> Result<(), ModelFileError> {
    let mut diffs = Vec::new();
    let (view, takes) = (protocol.view, in_channels(model));
    if view.channels() != takes {
        diffs.push(format!(
            "view.encoding = {} gives {} input channels per beam, but the model in \
             config.json takes {takes} ({})",
            name(view.encoding()),
            view.channels(),
            encoding_of(takes)
        ));
    }
    if let Some(recipe) = &protocol.recipe {
        if recipe.view() != view {
            diffs.push(format!(
                "recipe gives the view {:?}, but view is {view:?}",
                recipe.view()
            ));
        }
        if let AnyModel::OdeLstm(m) = model {
            let (r, c) = (recipe.refinements, m.config());
            for (field, want, has) in [
                ("pilot_skip", r.pilot_skip, c.pilot_skip),
                ("bump_head", r.bump_head, c.bump_head),
                ("anchored", r.anchored, c.anchored),
            ] {
                if want != has {
                    diffs.push(format!(
                        "recipe.refinements.{field} = {want}, but config.json has {field} = {has}"
                    ));
                }
            }
        }
    }
    if diffs.is_empty() {
        return Ok(());
    }
    Err(ModelFileError::Json {
        path: dir.join(PROTOCOL_FILE),
        message: format!(
            "describes another model than config.json beside it: {}; this protocol.json \
             belongs to other weights (another --preset or design flags): put back the \
             protocol.json that was written with these weights, or retrain with `aoba train`",
            diffs.join("; ")
        ),
    })
}

/// Input channels per beam the model takes.
fn in_channels(model: &AnyModel) -> usize {
    match model {
        AnyModel::OdeLstm(m) => m.in_channels(),
        AnyModel::Lstm(m) => m.in_channels(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bridge::{ModelConfig, ModelKind, ModelRecipe, Preset};
    use crate::engine::network::Network;

    fn model_of(recipe: &ModelRecipe) -> AnyModel {
        match recipe.config() {
            ModelConfig::OdeLstm(c) => AnyModel::OdeLstm(Box::new(Network::init(&c, 0).unwrap())),
            ModelConfig::Lstm(c) => AnyModel::Lstm(Box::new(Network::init(&c, 0).unwrap())),
        }
    }

    #[test]
    fn a_protocol_file_of_another_preset_is_refused_naming_both_files() {
        let refined = ModelRecipe::new(ModelKind::Track, Preset::Refined);
        let paper = ModelRecipe::new(ModelKind::Track, Preset::Paper);
        let model = model_of(&refined);
        let dir = Path::new("models/m");
        check(dir, &ProtocolFile::of(&refined, &[10.0]), &model).unwrap();
        let e = check(dir, &ProtocolFile::of(&paper, &[10.0]), &model)
            .unwrap_err()
            .to_string();
        assert!(
            e.starts_with("models/m/protocol.json: describes another model than config.json")
                && e.contains("view.encoding = re-im gives 2 input channels per beam")
                && e.contains("takes 5 (physics)"),
            "{e}"
        );
        // The LSTM baseline has no refinements to disagree on, only its view.
        let lstm = ModelRecipe::new(ModelKind::Lstm, Preset::Refined);
        check(dir, &ProtocolFile::of(&lstm, &[10.0]), &model_of(&lstm)).unwrap();
    }
}
