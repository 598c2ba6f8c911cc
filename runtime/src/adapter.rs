//! Which adapter renders: `--backend` (any GPU, one graphics API, or the CPU), `--adapter N` (one
//! of those `--list-adapters` numbers, for a machine with several), and that list.

use crate::gpu::{Gpu, GpuError};

/// What `--backend` selects.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// A GPU where one opens and passes the start-up self-check, else the CPU.
    Auto,
    /// A GPU of any graphics API `WGPU_BACKEND` allows (all when unset), or an error.
    Gpu,
    /// A GPU of this graphics API only, whatever `WGPU_BACKEND` says, or an error.
    Api(wgpu::Backend),
    Cpu,
}

/// The graphics APIs `--backend` can name, as it spells them.
const APIS: [(&str, wgpu::Backend); 4] = [
    ("vulkan", wgpu::Backend::Vulkan),
    ("gl", wgpu::Backend::Gl),
    ("metal", wgpu::Backend::Metal),
    ("dx12", wgpu::Backend::Dx12),
];

impl std::str::FromStr for Backend {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "auto" => Ok(Backend::Auto),
            "gpu" => Ok(Backend::Gpu),
            "cpu" => Ok(Backend::Cpu),
            _ => {
                APIS.iter().find(|(name, _)| *name == s).map(|&(_, api)| Backend::Api(api)).ok_or_else(|| {
                    format!("unknown backend '{s}' (expected auto, gpu, cpu, vulkan, gl, metal or dx12)")
                })
            }
        }
    }
}

impl Backend {
    /// The wgpu backends an adapter may come from (none for the CPU).
    pub fn wgpu_backends(self) -> wgpu::Backends {
        match self {
            Backend::Auto | Backend::Gpu => wgpu::Backends::all().with_env(),
            Backend::Api(api) => api.into(),
            Backend::Cpu => wgpu::Backends::empty(),
        }
    }
}

fn instance(backends: wgpu::Backends) -> wgpu::Instance {
    let mut descriptor = wgpu::InstanceDescriptor::new_without_display_handle_from_env();
    descriptor.backends = backends;
    wgpu::Instance::new(descriptor)
}

/// The adapters `backend` may use, in the order `--list-adapters` numbers them.
pub fn adapters(backend: Backend) -> Vec<wgpu::Adapter> {
    pollster::block_on(instance(backend.wgpu_backends()).enumerate_adapters(backend.wgpu_backends()))
}

/// "name (backend, device type)", as logs and benchmark lines name an adapter.
pub fn describe(info: &wgpu::AdapterInfo) -> String {
    format!("{} ({:?}, {:?})", info.name, info.backend, info.device_type)
}

/// `--list-adapters`: one numbered line per adapter `backend` may use, with its driver.
pub fn list(backend: Backend) -> String {
    let lines: Vec<String> = adapters(backend)
        .iter()
        .enumerate()
        .map(|(i, adapter)| {
            let info = adapter.get_info();
            let driver = [info.driver.as_str(), info.driver_info.as_str()].map(str::trim);
            format!("{i}: {}, driver {}", describe(&info), driver.join(" ").trim())
        })
        .collect();
    if lines.is_empty() {
        "no GPU adapter found; thinfilm-render renders on the CPU".to_string()
    } else {
        lines.join("\n") + "\n(pick one with --adapter N)"
    }
}

/// Opens the device of adapter `index` in [`adapters`], or (none) of the adapter wgpu prefers
/// among `backend`'s.
pub fn open(backend: Backend, index: Option<usize>) -> Result<Gpu, GpuError> {
    let adapter = match index {
        Some(index) => {
            let mut all = adapters(backend);
            let count = all.len();
            if index >= count {
                return Err(GpuError::NoSuchAdapter { index, count });
            }
            all.swap_remove(index)
        }
        None => {
            let options = wgpu::RequestAdapterOptions {
                power_preference: wgpu::PowerPreference::HighPerformance,
                ..Default::default()
            };
            pollster::block_on(instance(backend.wgpu_backends()).request_adapter(&options))
                .map_err(|e| GpuError::NoAdapter(e.to_string()))?
        }
    };
    Gpu::from_adapter(adapter)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn backends_parse_by_name_and_unknown_ones_are_refused_with_the_choices() {
        assert_eq!("gl".parse(), Ok(Backend::Api(wgpu::Backend::Gl)));
        assert_eq!("dx12".parse(), Ok(Backend::Api(wgpu::Backend::Dx12)));
        assert_eq!("auto".parse(), Ok(Backend::Auto));
        let error = "opengl".parse::<Backend>().unwrap_err();
        assert!(error.contains("'opengl'") && error.contains("vulkan, gl, metal or dx12"), "{error}");
        assert_eq!(Backend::Api(wgpu::Backend::Metal).wgpu_backends(), wgpu::Backends::METAL);
        assert!(Backend::Cpu.wgpu_backends().is_empty());
    }
}
