//! Compiled-kernel statistics (registers, spills, instruction counts) through
//! VK_KHR_pipeline_executable_properties, where the driver offers it (NVIDIA does).

use super::{GpuResult, Kernel, VkCall};
use ash::vk;
use std::ffi::CStr;

/// One executable of a pipeline (a compute pipeline has one, or one per subgroup size)
/// with the driver's statistics, each as (name, value, description).
#[derive(Clone, Debug)]
pub struct KernelExecutable {
    pub name: String,
    pub description: String,
    pub subgroup_size: u32,
    pub statistics: Vec<(String, String, String)>,
}

fn text(chars: &[std::ffi::c_char]) -> String {
    // SAFETY: the driver fills fixed-size, NUL-terminated arrays.
    let bytes: &[u8] = unsafe { std::slice::from_raw_parts(chars.as_ptr().cast(), chars.len()) };
    CStr::from_bytes_until_nul(bytes)
        .map(|c| c.to_string_lossy().into_owned())
        .unwrap_or_default()
}

impl Kernel {
    /// The driver's statistics of this kernel; `None` when the device does not offer
    /// VK_KHR_pipeline_executable_properties.
    pub fn statistics(&self) -> GpuResult<Option<Vec<KernelExecutable>>> {
        let Some(ext) = &self.shared.pipeline_executables else {
            return Ok(None);
        };
        let info = vk::PipelineInfoKHR::default().pipeline(self.raw);
        // SAFETY: the pipeline was created with CAPTURE_STATISTICS on this device.
        let executables = unsafe { ext.get_pipeline_executable_properties(&info) }
            .call("vkGetPipelineExecutablePropertiesKHR")?;
        let mut out = Vec::new();
        for (i, e) in executables.iter().enumerate() {
            let exe = vk::PipelineExecutableInfoKHR::default()
                .pipeline(self.raw)
                .executable_index(i as u32);
            // SAFETY: as above; i < the executable count just read.
            let stats = unsafe { ext.get_pipeline_executable_statistics(&exe) }
                .call("vkGetPipelineExecutableStatisticsKHR")?;
            let statistics = stats
                .iter()
                .map(|s| {
                    // SAFETY: `format` says which union member the driver wrote.
                    let value = unsafe {
                        match s.format {
                            vk::PipelineExecutableStatisticFormatKHR::BOOL32 => {
                                (s.value.b32 != 0).to_string()
                            }
                            vk::PipelineExecutableStatisticFormatKHR::INT64 => {
                                s.value.i64.to_string()
                            }
                            vk::PipelineExecutableStatisticFormatKHR::UINT64 => {
                                s.value.u64.to_string()
                            }
                            vk::PipelineExecutableStatisticFormatKHR::FLOAT64 => {
                                format!("{:.3}", s.value.f64)
                            }
                            _ => "?".into(),
                        }
                    };
                    (text(&s.name), value, text(&s.description))
                })
                .collect();
            out.push(KernelExecutable {
                name: text(&e.name),
                description: text(&e.description),
                subgroup_size: e.subgroup_size,
                statistics,
            });
        }
        Ok(Some(out))
    }
}
