//! What one renderer built on a device that the next may take instead of building it again. The
//! start-up self-check hands what it built to the render that follows it: on a software adapter
//! compiling the tracer's pipeline is most of a renderer's set-up (lavapipe: about 40 ms, and as
//! much again at its first dispatch), and the check's environment and LUT are the built-in
//! scene's. So what the check built costs the start-up once, not twice, and the render runs the
//! very pipeline the check held to the CPU path. Only what is exactly what the later renderer would
//! build is reused.

use crate::env::EnvLevel;
use std::time::Instant;
use thinfilm_bake::lut::Lut;
use thinfilm_bake::measure::elapsed_ms;

/// An entry point and the pipeline constants it is compiled with.
type PipelineKey = (&'static str, Vec<(&'static str, f64)>);

/// Something built, what it was built from, and what building it took.
struct Entry<K, V> {
    key: K,
    value: V,
    build_ms: f64,
}

/// Built resources of one device, each beside what it was built from.
pub struct Reuse {
    /// Off for a renderer built on its own: nothing is kept, so nothing is copied to compare.
    keep: bool,
    /// The device everything here belongs to; none of it is valid on another.
    device: Option<wgpu::Device>,
    layout: Option<(wgpu::BindGroupLayout, wgpu::PipelineLayout)>,
    pipelines: Vec<Entry<PipelineKey, wgpu::ComputePipeline>>,
    /// The last environment and LUT textures built (one each: they are megabytes).
    env: Vec<Entry<Vec<EnvLevel>, wgpu::Texture>>,
    luts: Vec<Entry<Vec<Lut>, wgpu::Texture>>,
    reused_ms: f64,
}

impl Default for Reuse {
    fn default() -> Self {
        Reuse {
            keep: true,
            device: None,
            layout: None,
            pipelines: Vec::new(),
            env: Vec::new(),
            luts: Vec::new(),
            reused_ms: 0.0,
        }
    }
}

impl Reuse {
    /// Keeps nothing and finds nothing: every resource is built.
    pub(crate) fn nothing() -> Reuse {
        Reuse { keep: false, ..Default::default() }
    }

    /// Milliseconds it took to build what was reused since: what reusing saved.
    pub fn reused_ms(&self) -> f64 {
        self.reused_ms
    }

    /// Ready for renderers on `device`: what another device built is forgotten.
    pub(crate) fn on(&mut self, device: &wgpu::Device) -> &mut Reuse {
        if self.device.as_ref() != Some(device) {
            *self = Reuse { device: Some(device.clone()), ..Default::default() };
        }
        self
    }

    /// Forgets everything built, so that nothing from a renderer that failed is reused.
    pub(crate) fn clear(&mut self) {
        *self = Reuse { reused_ms: self.reused_ms, ..Default::default() };
    }

    pub(crate) fn layout(
        &mut self,
        build: impl FnOnce() -> (wgpu::BindGroupLayout, wgpu::PipelineLayout),
    ) -> (wgpu::BindGroupLayout, wgpu::PipelineLayout) {
        if !self.keep {
            return build();
        }
        self.layout.get_or_insert_with(build).clone()
    }

    pub(crate) fn pipeline(
        &mut self,
        entry_point: &'static str,
        constants: &[(&'static str, f64)],
        build: impl FnOnce() -> wgpu::ComputePipeline,
    ) -> wgpu::ComputePipeline {
        let key = (entry_point, constants.to_vec());
        reused_or_built(self.keep, &mut self.pipelines, &key, usize::MAX, &mut self.reused_ms, build)
    }

    /// The environment texture holding `levels`.
    pub(crate) fn env(
        &mut self,
        levels: &[EnvLevel],
        build: impl FnOnce() -> wgpu::Texture,
    ) -> wgpu::Texture {
        reused_or_built(self.keep, &mut self.env, levels, 1, &mut self.reused_ms, build)
    }

    /// The LUT texture array holding `luts`.
    pub(crate) fn luts(&mut self, luts: &[Lut], build: impl FnOnce() -> wgpu::Texture) -> wgpu::Texture {
        reused_or_built(self.keep, &mut self.luts, luts, 1, &mut self.reused_ms, build)
    }
}

/// The value in `entries` built from `key`, else a new one from `build`, kept (at most `most`
/// entries, the newest) when `keep`. Keys compare in full (for a texture every texel, about a
/// millisecond for the built-in scene's few MB): reuse is exact, never a guess from a name or a
/// hash.
fn reused_or_built<K, Q, V>(
    keep: bool,
    entries: &mut Vec<Entry<K, V>>,
    key: &Q,
    most: usize,
    reused_ms: &mut f64,
    build: impl FnOnce() -> V,
) -> V
where
    K: PartialEq<Q>,
    Q: ToOwned<Owned = K> + ?Sized,
    V: Clone,
{
    if let Some(entry) = entries.iter().find(|e| e.key == *key) {
        *reused_ms += entry.build_ms;
        return entry.value.clone();
    }
    let started = Instant::now();
    let value = build();
    if keep {
        if entries.len() == most {
            entries.remove(0);
        }
        entries.push(Entry { key: key.to_owned(), value: value.clone(), build_ms: elapsed_ms(started) });
    }
    value
}
