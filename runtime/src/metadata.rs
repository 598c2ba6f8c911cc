//! The settings that made a frame, written into its EXR header as `key = value` lines in a fixed
//! order, in one text attribute (`ATTRIBUTE`): the exr crate writes custom attributes in the
//! order of a hash map, so one attribute per key would make the bytes of the same frame differ from
//! run to run (`thinfilm_bake::lut_file` does the same for LUTs).

use crate::film::FilmMethod;
use crate::prepare::Prepared;
use thinfilm_bake::lut_file::header_text;

/// Name of the EXR header attribute that carries the settings.
pub const ATTRIBUTE: &str = "thinfilm";

/// What the command line knows of a render beyond `Prepared`: where the scene and the
/// environment came from.
#[derive(Clone, Debug, PartialEq)]
pub struct Inputs {
    /// The scene file, or "builtin".
    pub scene: String,
    /// The environment as `--env` spells it (sky, color:R,G,B or a file), with its mapping.
    pub environment: String,
}

/// The settings text of the frame at `time` seconds: renderer version, inputs, film method,
/// primaries, size, samples, time, the real-time transport, and each LUT's own header (keys prefixed `lutN.`). Only ASCII,
/// other characters written as `\u{..}` escapes, as EXR text attributes hold bytes.
pub fn frame_settings(inputs: &Inputs, prepared: &Prepared, time: f32) -> String {
    let view = &prepared.view;
    let entries: [(&str, String); 16] = [
        ("renderer", concat!("thinfilm-render ", env!("CARGO_PKG_VERSION")).into()),
        ("scene", inputs.scene.clone()),
        ("environment", inputs.environment.clone()),
        ("film", prepared.film.name()),
        ("primaries", prepared.primaries.name().into()),
        ("aov", prepared.aov.name().into()),
        ("width", view.width.to_string()),
        ("height", view.height.to_string()),
        ("samples", prepared.samples.to_string()),
        ("time_s", time.to_string()),
        ("polarised", prepared.transport.polarised.to_string()),
        ("diagonal", prepared.transport.diagonal.to_string()),
        ("reflected_bounces", prepared.transport.reflected_bounces.to_string()),
        ("chord_rest", prepared.transport.chord_rest.to_string()),
        ("onward_reflections", prepared.transport.onward_reflections.to_string()),
        ("spectral_bands", prepared.transport.bands.to_string()),
    ];
    let mut text: String = entries.iter().map(|(key, value)| format!("{key} = {value}\n")).collect();
    if prepared.film == FilmMethod::Lut {
        for (i, lut) in prepared.luts.iter().enumerate() {
            text.extend(header_text(&lut.spec).lines().map(|entry| format!("lut{i}.{entry}\n")));
        }
    }
    text.chars().map(|c| if c.is_ascii() { c.to_string() } else { c.escape_unicode().to_string() }).collect()
}
