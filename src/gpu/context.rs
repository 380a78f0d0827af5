//! Instance, physical-device choice, logical device and the validation messenger.
//! Headless by default; [`Context::with_display`] adds the surface and swapchain
//! extensions a window needs (see `present.rs`).

use super::ray_tracing::{self, RayTracingSupport};
use super::{GpuError, GpuResult, VkCall};
use ash::vk;
use raw_window_handle::RawDisplayHandle;
use std::ffi::{c_void, CStr, CString};
use std::sync::{Arc, Mutex};

/// How to open the GPU.
#[derive(Clone, Debug, Default)]
pub struct GpuOptions {
    /// `INDEX` or a case-insensitive substring of the device name; `None` picks the
    /// first discrete GPU, else integrated, else any (lavapipe last).
    pub device: Option<String>,
    /// Enable VK_LAYER_KHRONOS_validation and collect its messages. `None` reads
    /// `PATHREGEN_VALIDATION=1` from the environment.
    pub validation: Option<bool>,
    /// Build kernels with their driver statistics (registers, spills) kept, where the
    /// device offers VK_KHR_pipeline_executable_properties (`Kernel::statistics`).
    pub kernel_statistics: bool,
    /// The watchdog: a submission that has not finished after this long fails with
    /// `GpuError::Timeout` naming the dispatch the GPU reached (None: wait forever).
    pub timeout: Option<std::time::Duration>,
    /// Enable the driver's own ray tracing (VK_KHR_acceleration_structure,
    /// VK_KHR_ray_tracing_pipeline, VK_KHR_deferred_host_operations and
    /// bufferDeviceAddress) where the device offers all of it, for the driver-rt
    /// benchmark peer; `Context::ray_tracing_support` says whether it was. Off, or on a
    /// device that lacks any of it, the device is opened exactly as without this.
    pub ray_tracing: bool,
    /// Bind read-only arrays marked by `texel_buffer` as uniform texel buffers rather
    /// than storage buffers (kernels read them through `Context::texel_reads`'s choice of
    /// SPIR-V). `None` reads `PATHREGEN_TEXEL_READS=0|1` from the environment, else
    /// picks texel buffers on CPU devices only: llvmpipe loads a storage buffer lane by
    /// lane and gathers a texel fetch for its 8 lanes at once (docs/results/lavapipe/cpu-peer).
    pub texel_reads: Option<bool>,
    /// The traversal's pass in the kernels (glsl/bvh.glsl BVH_IF_IF): one triangle test
    /// a pass (true) or all of a visited node's (false). `None` reads
    /// `PATHREGEN_TRAVERSAL_IF_IF=0|1` from the environment, else one test a pass on GPUs
    /// and all of a node's on CPU devices. On an H100 one test a pass makes Sibenik's and
    /// Sponza's PR 18-22% faster and the Cornell box's 1% (docs/results/gpu/h100-wave14).
    /// On lavapipe it makes PR on the Cornell box take 2.97-3.00x Mitsuba's time to equal
    /// error, against 2.66-2.72x (scripts/cpu-peer.sh, two runs each).
    pub traversal_if_if: Option<bool>,
}

/// What the renderer and the reports need to know of the device.
#[derive(Clone, Debug)]
pub struct DeviceInfo {
    pub index: usize,
    pub name: String,
    pub device_type: String,
    pub driver: String,
    pub api_version: String,
    pub subgroup_size: u32,
    /// Nanoseconds per timestamp tick.
    pub timestamp_period_ns: f32,
    pub max_storage_buffer_range: u64,
    /// The largest single memory allocation (Vulkan 1.1's maxMemoryAllocationSize).
    pub max_allocation_bytes: u64,
    /// The most texels one uniform texel buffer may hold.
    pub max_texel_buffer_elements: u64,
    pub max_workgroup_count_x: u32,
    /// Size of the largest device-local heap.
    pub device_local_bytes: u64,
    pub is_cpu: bool,
}

impl std::fmt::Display for DeviceInfo {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} [{}], driver {}, Vulkan {}, subgroup size {}",
            self.name, self.device_type, self.driver, self.api_version, self.subgroup_size
        )
    }
}

/// Validation messages collected by the debug messenger.
pub(crate) type MessageLog = Mutex<Vec<String>>;

/// Owner of the Vulkan instance and device; every resource holds an `Arc` of it, so
/// the device outlives them.
pub(crate) struct Shared {
    pub entry: ash::Entry,
    pub instance: ash::Instance,
    debug_instance: Option<ash::ext::debug_utils::Instance>,
    messenger: vk::DebugUtilsMessengerEXT,
    pub debug_device: Option<ash::ext::debug_utils::Device>,
    pub device: ash::Device,
    pub memory_properties: vk::PhysicalDeviceMemoryProperties,
    /// maxTexelBufferElements (`DeviceInfo::max_texel_buffer_elements`).
    pub max_texel_buffer_elements: u64,
    pub descriptor_pool: vk::DescriptorPool,
    pub messages: Box<MessageLog>,
    /// VK_KHR_pipeline_executable_properties, when the device has it: kernels are
    /// built with CAPTURE_STATISTICS so `Kernel::statistics` can read them.
    pub pipeline_executables: Option<ash::khr::pipeline_executable_properties::Device>,
    /// The driver's ray tracing, when requested and offered (`GpuOptions::ray_tracing`).
    pub ray_tracing: Option<super::ray_tracing::RayTracingDevice>,
}

impl Shared {
    /// Gives a Vulkan object a debug name (shown by validation and GPU debuggers).
    pub fn set_name<H: vk::Handle>(&self, handle: H, name: &str) {
        if let Some(debug) = &self.debug_device {
            if let Ok(name) = CString::new(name) {
                let info = vk::DebugUtilsObjectNameInfoEXT::default()
                    .object_handle(handle)
                    .object_name(&name);
                // SAFETY: the handle belongs to this device and is alive.
                let _ = unsafe { debug.set_debug_utils_object_name(&info) };
            }
        }
    }

    pub fn memory_type(&self, bits: u32, wanted: vk::MemoryPropertyFlags) -> Option<u32> {
        (0..self.memory_properties.memory_type_count).find(|&i| {
            bits & (1 << i) != 0
                && self.memory_properties.memory_types[i as usize]
                    .property_flags
                    .contains(wanted)
        })
    }
}

impl Drop for Shared {
    fn drop(&mut self) {
        // SAFETY: all resources holding an Arc<Shared> are gone; the device is idle
        // after wait_idle, so destroying pool, device, messenger, instance is sound.
        unsafe {
            let _ = self.device.device_wait_idle();
            self.device
                .destroy_descriptor_pool(self.descriptor_pool, None);
            self.device.destroy_device(None);
            if let Some(d) = &self.debug_instance {
                d.destroy_debug_utils_messenger(self.messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// An open GPU: device, one compute queue, a command buffer, timestamp queries.
pub struct Context {
    pub(crate) shared: Arc<Shared>,
    pub(crate) queue: vk::Queue,
    pub(crate) command_pool: vk::CommandPool,
    pub(crate) command_buffer: vk::CommandBuffer,
    pub(crate) fence: vk::Fence,
    pub(crate) query_pool: vk::QueryPool,
    pub(crate) timestamp_valid_bits: u32,
    pub(crate) physical: vk::PhysicalDevice,
    pub(crate) queue_family: u32,
    /// Opened with the surface and swapchain extensions (for `Presenter`).
    pub(crate) presentable: bool,
    /// Crash markers (kajiya's): word 0 is written by the GPU before each dispatch with
    /// its 1-based index in the submission, so a lost device or a watchdog timeout names
    /// the dispatch the GPU reached, not the last one recorded. Word 1 releases a
    /// dispatch stalled on purpose (`debug_control`).
    pub(crate) markers: super::resources::Staging,
    pub(crate) timeout: Option<std::time::Duration>,
    /// A submission timed out and may still run: later submissions fail at once and
    /// drop leaves the device to the process exit.
    pub(crate) poisoned: std::cell::Cell<bool>,
    pub(crate) ray_tracing_support: RayTracingSupport,
    texel_reads: bool,
    traversal_if_if: bool,
    subgroup_clock: bool,
    info: DeviceInfo,
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: Vulkan passes valid callback data; `user` is the Box<MessageLog> that
    // Shared owns and that outlives the messenger.
    let message = unsafe {
        if data.is_null() || (*data).p_message.is_null() {
            String::from("(no message)")
        } else {
            CStr::from_ptr((*data).p_message)
                .to_string_lossy()
                .into_owned()
        }
    };
    let log = unsafe { &*(user as *const MessageLog) };
    if let Ok(mut log) = log.lock() {
        log.push(format!("[{severity:?} {kind:?}] {message}"));
    }
    vk::FALSE
}

const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Queries of the timestamp pool (two per timed scope).
pub(crate) const MAX_TIMESTAMPS: u32 = 256;

impl Context {
    /// Opens the Vulkan device chosen by `options`, checking every feature pathregen
    /// needs before creating it.
    pub fn new(options: &GpuOptions) -> GpuResult<Self> {
        Self::open(options, None)
    }

    /// Like [`Self::new`], and able to present to windows of `display`: enables
    /// VK_KHR_surface and the platform's surface extension on the instance and
    /// VK_KHR_swapchain on the device.
    pub fn with_display(options: &GpuOptions, display: RawDisplayHandle) -> GpuResult<Self> {
        Self::open(options, Some(display))
    }

    fn open(options: &GpuOptions, display: Option<RawDisplayHandle>) -> GpuResult<Self> {
        let validation = options
            .validation
            .unwrap_or_else(|| std::env::var("PATHREGEN_VALIDATION").is_ok_and(|v| v == "1"));
        // SAFETY: loading the system Vulkan loader; the Entry is kept in Shared.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| GpuError::Loader(e.to_string()))?;

        let app_name = c"pathregen";
        let app = vk::ApplicationInfo::default()
            .application_name(app_name)
            .engine_name(app_name)
            .api_version(vk::API_VERSION_1_2);
        let mut layers = Vec::new();
        let mut extensions = Vec::new();
        if validation {
            // SAFETY: plain enumeration call on a loaded entry.
            let available = unsafe { entry.enumerate_instance_layer_properties() }
                .call("vkEnumerateInstanceLayerProperties")?;
            let has_layer = available
                .iter()
                .any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == VALIDATION_LAYER));
            if !has_layer {
                return Err(GpuError::MissingFeature {
                    device: "instance".into(),
                    feature: "VK_LAYER_KHRONOS_validation (PATHREGEN_VALIDATION=1; Debian: \
                              apt-get install vulkan-validationlayers)"
                        .into(),
                });
            }
            layers.push(VALIDATION_LAYER.as_ptr());
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
        }
        if let Some(display) = display {
            let surface = ash_window::enumerate_required_extensions(display)
                .call("vkEnumerateInstanceExtensionProperties (surface extensions)")?;
            extensions.extend_from_slice(surface);
        }
        let messages: Box<MessageLog> = Box::new(Mutex::new(Vec::new()));
        let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
            .message_severity(
                vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                    | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR,
            )
            .message_type(
                vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                    | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                    | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
            )
            .pfn_user_callback(Some(debug_callback))
            .user_data(&*messages as *const MessageLog as *mut c_void);
        let mut instance_info = vk::InstanceCreateInfo::default()
            .application_info(&app)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if validation {
            instance_info = instance_info.push_next(&mut messenger_info);
        }
        // SAFETY: the create info and everything it points to lives across the call.
        let instance = match unsafe { entry.create_instance(&instance_info, None) } {
            Ok(i) => i,
            // The loader found no driver at all.
            Err(vk::Result::ERROR_INCOMPATIBLE_DRIVER)
            | Err(vk::Result::ERROR_INITIALIZATION_FAILED) => return Err(GpuError::NoDevice),
            Err(result) => {
                return Err(GpuError::Vulkan {
                    call: "vkCreateInstance",
                    result,
                })
            }
        };
        let (debug_instance, messenger) = if validation {
            let d = ash::ext::debug_utils::Instance::new(&entry, &instance);
            // SAFETY: instance is alive; the messenger is destroyed before it in Drop.
            let m = unsafe { d.create_debug_utils_messenger(&messenger_info, None) }
                .call("vkCreateDebugUtilsMessengerEXT")?;
            (Some(d), m)
        } else {
            (None, vk::DebugUtilsMessengerEXT::null())
        };

        // From here on, a failure must destroy the instance: wrap it in a guard.
        let guard = InstanceGuard {
            instance: &instance,
            debug: debug_instance.as_ref(),
            messenger,
        };
        let chosen = choose_device(&instance, options.device.as_deref())?;
        let (physical, index) = chosen;
        let info = describe_device(&instance, physical, index);
        let texel_reads = options
            .texel_reads
            .or_else(|| env_switch("PATHREGEN_TEXEL_READS"))
            .unwrap_or(info.is_cpu);
        let traversal_if_if = options
            .traversal_if_if
            .or_else(|| env_switch("PATHREGEN_TRAVERSAL_IF_IF"))
            .unwrap_or(!info.is_cpu);
        check_features(&instance, physical, &info)?;

        // SAFETY: physical is a handle enumerated from this instance.
        let families = unsafe { instance.get_physical_device_queue_family_properties(physical) };
        let family = families
            .iter()
            .position(|f| f.queue_flags.contains(vk::QueueFlags::COMPUTE))
            .ok_or_else(|| GpuError::MissingFeature {
                device: info.name.clone(),
                feature: "a compute queue".into(),
            })? as u32;
        let timestamp_valid_bits = families[family as usize].timestamp_valid_bits;

        let priorities = [1.0f32];
        let queue_info = [vk::DeviceQueueCreateInfo::default()
            .queue_family_index(family)
            .queue_priorities(&priorities)];
        let mut device_extensions = Vec::new();
        if display.is_some() {
            check_swapchain_extension(&instance, physical, &info)?;
            device_extensions.push(ash::khr::swapchain::NAME.as_ptr());
        }
        let executable_stats =
            options.kernel_statistics && has_pipeline_executable_properties(&instance, physical);
        if executable_stats {
            device_extensions.push(ash::khr::pipeline_executable_properties::NAME.as_ptr());
        }
        // The subgroup clock (the path tracer's cycle profile) wherever it is offered:
        // enabling it costs nothing.
        let subgroup_clock = has_subgroup_clock(&instance, physical);
        if subgroup_clock {
            device_extensions.push(ash::khr::shader_clock::NAME.as_ptr());
        }
        // The driver's ray tracing only when asked for and wholly offered; otherwise
        // nothing of it is enabled.
        let ray_tracing_offer = if options.ray_tracing {
            ray_tracing::query_offer(&instance, physical)
        } else {
            Err(String::new())
        };
        let ray_tracing_support = match &ray_tracing_offer {
            Ok(_) => RayTracingSupport::Enabled,
            Err(_) if !options.ray_tracing => RayTracingSupport::NotRequested,
            Err(missing) => RayTracingSupport::NotOffered {
                missing: missing.clone(),
            },
        };
        let ray_tracing_on = ray_tracing_offer.is_ok();
        if ray_tracing_on {
            device_extensions.extend(ray_tracing::EXTENSIONS.iter().map(|e| e.as_ptr()));
        }
        let features = vk::PhysicalDeviceFeatures::default().shader_float64(true);
        let mut features12 = vk::PhysicalDeviceVulkan12Features::default()
            .scalar_block_layout(true)
            .host_query_reset(true)
            .buffer_device_address(ray_tracing_on);
        let mut accel_features = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default()
            .acceleration_structure(true);
        let mut pipeline_features =
            vk::PhysicalDeviceRayTracingPipelineFeaturesKHR::default().ray_tracing_pipeline(true);
        let mut executable_features =
            vk::PhysicalDevicePipelineExecutablePropertiesFeaturesKHR::default()
                .pipeline_executable_info(true);
        let mut clock_features =
            vk::PhysicalDeviceShaderClockFeaturesKHR::default().shader_subgroup_clock(true);
        let mut device_info = vk::DeviceCreateInfo::default()
            .queue_create_infos(&queue_info)
            .enabled_extension_names(&device_extensions)
            .enabled_features(&features)
            .push_next(&mut features12);
        if subgroup_clock {
            device_info = device_info.push_next(&mut clock_features);
        }
        if executable_stats {
            device_info = device_info.push_next(&mut executable_features);
        }
        if ray_tracing_on {
            device_info = device_info
                .push_next(&mut accel_features)
                .push_next(&mut pipeline_features);
        }
        // SAFETY: features were checked above; create info lives across the call.
        let device = unsafe { instance.create_device(physical, &device_info, None) }
            .call("vkCreateDevice")?;
        std::mem::forget(guard);

        // SAFETY: physical belongs to instance.
        let memory_properties = unsafe { instance.get_physical_device_memory_properties(physical) };
        let pool_sizes = [
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::STORAGE_BUFFER,
                descriptor_count: 4096,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_BUFFER,
                descriptor_count: 512,
            },
            vk::DescriptorPoolSize {
                ty: vk::DescriptorType::UNIFORM_TEXEL_BUFFER,
                descriptor_count: 4096,
            },
        ];
        let pool_info = vk::DescriptorPoolCreateInfo::default()
            .flags(vk::DescriptorPoolCreateFlags::FREE_DESCRIPTOR_SET)
            .max_sets(512)
            .pool_sizes(&pool_sizes);
        // SAFETY: device is alive; the pool is destroyed in Shared::drop.
        let descriptor_pool = unsafe { device.create_descriptor_pool(&pool_info, None) }
            .call("vkCreateDescriptorPool")?;
        let debug_device =
            validation.then(|| ash::ext::debug_utils::Device::new(&instance, &device));
        let pipeline_executables = executable_stats
            .then(|| ash::khr::pipeline_executable_properties::Device::new(&instance, &device));
        let ray_tracing = ray_tracing_offer
            .ok()
            .map(|limits| ray_tracing::RayTracingDevice {
                accel: ash::khr::acceleration_structure::Device::new(&instance, &device),
                pipeline: ash::khr::ray_tracing_pipeline::Device::new(&instance, &device),
                limits,
            });
        let shared = Arc::new(Shared {
            entry,
            instance,
            debug_instance,
            messenger,
            debug_device,
            device,
            memory_properties,
            max_texel_buffer_elements: info.max_texel_buffer_elements,
            descriptor_pool,
            messages,
            pipeline_executables,
            ray_tracing,
        });
        let d = &shared.device;
        // SAFETY: the device is alive and these objects are destroyed in Context::drop.
        let (queue, command_pool, command_buffer, fence, query_pool) = unsafe {
            let queue = d.get_device_queue(family, 0);
            let command_pool = d
                .create_command_pool(
                    &vk::CommandPoolCreateInfo::default()
                        .queue_family_index(family)
                        .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                    None,
                )
                .call("vkCreateCommandPool")?;
            let command_buffer = d
                .allocate_command_buffers(
                    &vk::CommandBufferAllocateInfo::default()
                        .command_pool(command_pool)
                        .level(vk::CommandBufferLevel::PRIMARY)
                        .command_buffer_count(1),
                )
                .call("vkAllocateCommandBuffers")?[0];
            let fence = d
                .create_fence(&vk::FenceCreateInfo::default(), None)
                .call("vkCreateFence")?;
            let query_pool = d
                .create_query_pool(
                    &vk::QueryPoolCreateInfo::default()
                        .query_type(vk::QueryType::TIMESTAMP)
                        .query_count(MAX_TIMESTAMPS),
                    None,
                )
                .call("vkCreateQueryPool")?;
            (queue, command_pool, command_buffer, fence, query_pool)
        };
        shared.set_name(queue, "compute queue");
        shared.set_name(command_buffer, "main command buffer");
        shared.set_name(query_pool, "timestamps");
        let markers = super::resources::Staging::create(&shared, "crash markers", 12)?;
        Ok(Self {
            markers,
            timeout: options.timeout,
            poisoned: std::cell::Cell::new(false),
            shared,
            queue,
            command_pool,
            command_buffer,
            fence,
            query_pool,
            timestamp_valid_bits,
            physical,
            queue_family: family,
            presentable: display.is_some(),
            ray_tracing_support,
            texel_reads,
            traversal_if_if,
            subgroup_clock,
            info,
        })
    }

    pub fn info(&self) -> &DeviceInfo {
        &self.info
    }

    /// Whether kernels report the driver's statistics (`Kernel::statistics`): the device
    /// offers VK_KHR_pipeline_executable_properties and the context was opened with
    /// `GpuOptions::kernel_statistics`.
    pub fn reports_kernel_statistics(&self) -> bool {
        self.shared.pipeline_executables.is_some()
    }

    /// Whether kernels may read the subgroup clock (VK_KHR_shader_clock's
    /// shaderSubgroupClock, enabled wherever the device offers it).
    pub fn has_subgroup_clock(&self) -> bool {
        self.subgroup_clock
    }

    /// Whether the kernels' traversal tests one triangle a pass
    /// (`GpuOptions::traversal_if_if`, resolved when the device was opened).
    pub fn traversal_if_if(&self) -> bool {
        self.traversal_if_if
    }

    /// Whether kernels should read their read-only arrays through uniform texel buffers
    /// (`GpuOptions::texel_reads`, resolved when the device was opened).
    pub fn texel_reads(&self) -> bool {
        self.texel_reads
    }

    /// A host-visible buffer of two words a kernel may bind for debugging: word 0 is
    /// the crash marker, word 1 is set to 1 by the host when the watchdog fires, to
    /// release a dispatch that stalls on purpose.
    pub fn debug_control(&self) -> &super::Buffer {
        &self.markers.buffer
    }

    /// Validation messages so far (empty unless validation is on), and clears them.
    pub fn take_validation_messages(&self) -> Vec<String> {
        self.shared
            .messages
            .lock()
            .map(|mut m| std::mem::take(&mut *m))
            .unwrap_or_default()
    }

    /// Lists the Vulkan devices as `INDEX: NAME [TYPE]` lines.
    pub fn list_devices() -> GpuResult<Vec<String>> {
        // SAFETY: as in Context::new; the instance is destroyed before returning.
        unsafe {
            let entry = ash::Entry::load().map_err(|e| GpuError::Loader(e.to_string()))?;
            let app = vk::ApplicationInfo::default().api_version(vk::API_VERSION_1_2);
            let instance = entry
                .create_instance(
                    &vk::InstanceCreateInfo::default().application_info(&app),
                    None,
                )
                .call("vkCreateInstance")?;
            let devices = instance.enumerate_physical_devices().unwrap_or_default();
            let list = devices
                .iter()
                .enumerate()
                .map(|(i, &p)| {
                    let d = describe_device(&instance, p, i);
                    format!("{i}: {d}")
                })
                .collect();
            instance.destroy_instance(None);
            Ok(list)
        }
    }
}

impl Drop for Context {
    fn drop(&mut self) {
        if self.poisoned.get() {
            return; // a submission may still run: leave everything to the process exit
        }
        let d = &self.shared.device;
        // SAFETY: wait_idle makes sure nothing recorded is still running.
        unsafe {
            let _ = d.device_wait_idle();
            d.destroy_query_pool(self.query_pool, None);
            d.destroy_fence(self.fence, None);
            d.destroy_command_pool(self.command_pool, None);
        }
    }
}

/// Destroys the instance if device creation fails half way.
struct InstanceGuard<'a> {
    instance: &'a ash::Instance,
    debug: Option<&'a ash::ext::debug_utils::Instance>,
    messenger: vk::DebugUtilsMessengerEXT,
}

impl Drop for InstanceGuard<'_> {
    fn drop(&mut self) {
        // SAFETY: no device was created from this instance.
        unsafe {
            if let Some(d) = self.debug {
                d.destroy_debug_utils_messenger(self.messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

/// A kernel choice set by environment variable `name`: "1" on, "0" off, else None (the
/// device's default).
fn env_switch(name: &str) -> Option<bool> {
    match std::env::var(name).as_deref() {
        Ok("1") => Some(true),
        Ok("0") => Some(false),
        _ => None,
    }
}

fn choose_device(
    instance: &ash::Instance,
    wanted: Option<&str>,
) -> GpuResult<(vk::PhysicalDevice, usize)> {
    // SAFETY: enumeration on a live instance.
    let devices =
        unsafe { instance.enumerate_physical_devices() }.call("vkEnumeratePhysicalDevices")?;
    if devices.is_empty() {
        return Err(GpuError::NoDevice);
    }
    let names: Vec<(String, vk::PhysicalDeviceType)> = devices
        .iter()
        .map(|&p| {
            // SAFETY: p comes from this instance.
            let props = unsafe { instance.get_physical_device_properties(p) };
            let name = props
                .device_name_as_c_str()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default();
            (name, props.device_type)
        })
        .collect();
    if let Some(w) = wanted {
        if let Ok(i) = w.parse::<usize>() {
            if i < devices.len() {
                return Ok((devices[i], i));
            }
        } else if let Some(i) = names
            .iter()
            .position(|(n, _)| n.to_lowercase().contains(&w.to_lowercase()))
        {
            return Ok((devices[i], i));
        }
        let available = names
            .iter()
            .enumerate()
            .map(|(i, (n, _))| format!("{i}: {n}"))
            .collect::<Vec<_>>()
            .join(", ");
        return Err(GpuError::DeviceNotFound {
            requested: w.to_string(),
            available,
        });
    }
    let rank = |t: vk::PhysicalDeviceType| match t {
        vk::PhysicalDeviceType::DISCRETE_GPU => 0,
        vk::PhysicalDeviceType::INTEGRATED_GPU => 1,
        vk::PhysicalDeviceType::VIRTUAL_GPU => 2,
        vk::PhysicalDeviceType::CPU => 4,
        _ => 3,
    };
    let best = (0..devices.len())
        .min_by_key(|&i| rank(names[i].1))
        .unwrap_or(0);
    Ok((devices[best], best))
}

fn describe_device(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    index: usize,
) -> DeviceInfo {
    let mut subgroup = vk::PhysicalDeviceSubgroupProperties::default();
    let mut driver = vk::PhysicalDeviceDriverProperties::default();
    let mut maintenance3 = vk::PhysicalDeviceMaintenance3Properties::default();
    let mut props2 = vk::PhysicalDeviceProperties2::default()
        .push_next(&mut subgroup)
        .push_next(&mut driver)
        .push_next(&mut maintenance3);
    // SAFETY: physical belongs to instance; props2 chain lives across the call.
    unsafe { instance.get_physical_device_properties2(physical, &mut props2) };
    let props = props2.properties;
    let memory = unsafe { instance.get_physical_device_memory_properties(physical) };
    let device_local_bytes = memory.memory_heaps[..memory.memory_heap_count as usize]
        .iter()
        .filter(|h| h.flags.contains(vk::MemoryHeapFlags::DEVICE_LOCAL))
        .map(|h| h.size)
        .max()
        .unwrap_or(0);
    let cstr = |c: Result<&CStr, _>| {
        c.map(|s: &CStr| s.to_string_lossy().into_owned())
            .unwrap_or_default()
    };
    let v = props.api_version;
    DeviceInfo {
        index,
        name: cstr(props.device_name_as_c_str()),
        device_type: format!("{:?}", props.device_type),
        driver: format!(
            "{} {}",
            cstr(driver.driver_name_as_c_str()),
            cstr(driver.driver_info_as_c_str())
        )
        .trim()
        .to_string(),
        api_version: format!(
            "{}.{}.{}",
            vk::api_version_major(v),
            vk::api_version_minor(v),
            vk::api_version_patch(v)
        ),
        subgroup_size: subgroup.subgroup_size,
        timestamp_period_ns: props.limits.timestamp_period,
        max_storage_buffer_range: props.limits.max_storage_buffer_range as u64,
        max_allocation_bytes: maintenance3.max_memory_allocation_size,
        max_texel_buffer_elements: props.limits.max_texel_buffer_elements as u64,
        max_workgroup_count_x: props.limits.max_compute_work_group_count[0],
        device_local_bytes,
        is_cpu: props.device_type == vk::PhysicalDeviceType::CPU,
    }
}

/// What pathregen requires of a device, as queried.
#[derive(Clone, Copy, Debug)]
struct Capabilities {
    api_version: u32,
    subgroup_stages: vk::ShaderStageFlags,
    subgroup_operations: vk::SubgroupFeatureFlags,
    shader_float64: bool,
    scalar_block_layout: bool,
    host_query_reset: bool,
    compute_timestamps: bool,
}

fn query_capabilities(instance: &ash::Instance, physical: vk::PhysicalDevice) -> Capabilities {
    // SAFETY: physical belongs to instance; the pNext chains live across the calls.
    unsafe {
        let props = instance.get_physical_device_properties(physical);
        let mut subgroup = vk::PhysicalDeviceSubgroupProperties::default();
        let mut props2 = vk::PhysicalDeviceProperties2::default().push_next(&mut subgroup);
        instance.get_physical_device_properties2(physical, &mut props2);
        let mut f12 = vk::PhysicalDeviceVulkan12Features::default();
        let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f12);
        instance.get_physical_device_features2(physical, &mut f2);
        Capabilities {
            api_version: props.api_version,
            subgroup_stages: subgroup.supported_stages,
            subgroup_operations: subgroup.supported_operations,
            shader_float64: f2.features.shader_float64 == vk::TRUE,
            scalar_block_layout: f12.scalar_block_layout == vk::TRUE,
            host_query_reset: f12.host_query_reset == vk::TRUE,
            compute_timestamps: props.limits.timestamp_compute_and_graphics == vk::TRUE,
        }
    }
}

/// Whether the device offers VK_KHR_pipeline_executable_properties with its
/// pipelineExecutableInfo feature.
fn has_pipeline_executable_properties(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
) -> bool {
    if !offers_extension(
        instance,
        physical,
        ash::khr::pipeline_executable_properties::NAME,
    ) {
        return false;
    }
    let mut f = vk::PhysicalDevicePipelineExecutablePropertiesFeaturesKHR::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f);
    // SAFETY: as above; the chain lives across the call.
    unsafe { instance.get_physical_device_features2(physical, &mut f2) };
    f.pipeline_executable_info == vk::TRUE
}

/// Whether the device lists extension `name` (false where the list cannot be read).
fn offers_extension(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    name: &std::ffi::CStr,
) -> bool {
    // SAFETY: physical belongs to instance.
    unsafe { instance.enumerate_device_extension_properties(physical) }
        .map(|exts| exts.iter().any(|e| e.extension_name_as_c_str() == Ok(name)))
        .unwrap_or(false)
}

/// Whether the device offers VK_KHR_shader_clock with its shaderSubgroupClock feature.
fn has_subgroup_clock(instance: &ash::Instance, physical: vk::PhysicalDevice) -> bool {
    if !offers_extension(instance, physical, ash::khr::shader_clock::NAME) {
        return false;
    }
    let mut f = vk::PhysicalDeviceShaderClockFeaturesKHR::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default().push_next(&mut f);
    // SAFETY: as above; the chain lives across the call.
    unsafe { instance.get_physical_device_features2(physical, &mut f2) };
    f.shader_subgroup_clock == vk::TRUE
}

fn check_swapchain_extension(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    info: &DeviceInfo,
) -> GpuResult<()> {
    // SAFETY: physical belongs to instance.
    let available = unsafe { instance.enumerate_device_extension_properties(physical) }
        .call("vkEnumerateDeviceExtensionProperties")?;
    if available
        .iter()
        .any(|e| e.extension_name_as_c_str() == Ok(ash::khr::swapchain::NAME))
    {
        Ok(())
    } else {
        Err(GpuError::MissingFeature {
            device: info.name.clone(),
            feature: "VK_KHR_swapchain (presenting to a window)".into(),
        })
    }
}

fn check_features(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
    info: &DeviceInfo,
) -> GpuResult<()> {
    check_capabilities(&query_capabilities(instance, physical), &info.name)
}

/// The first missing requirement, named, or Ok.
fn check_capabilities(c: &Capabilities, device: &str) -> GpuResult<()> {
    let missing = |feature: &str| GpuError::MissingFeature {
        device: device.to_string(),
        feature: feature.to_string(),
    };
    if c.api_version < vk::API_VERSION_1_2 {
        return Err(missing("Vulkan 1.2"));
    }
    if !c.subgroup_stages.contains(vk::ShaderStageFlags::COMPUTE) {
        return Err(missing("subgroup operations in compute shaders"));
    }
    for (flag, name) in [
        (vk::SubgroupFeatureFlags::BASIC, "subgroup basic operations"),
        (vk::SubgroupFeatureFlags::VOTE, "subgroup vote operations"),
        (
            vk::SubgroupFeatureFlags::BALLOT,
            "subgroup ballot operations",
        ),
        (
            vk::SubgroupFeatureFlags::ARITHMETIC,
            "subgroup arithmetic operations",
        ),
    ] {
        if !c.subgroup_operations.contains(flag) {
            return Err(missing(name));
        }
    }
    if !c.shader_float64 {
        return Err(missing("shaderFloat64 (the f64 accumulation film)"));
    }
    if !c.scalar_block_layout {
        return Err(missing("scalarBlockLayout"));
    }
    if !c.host_query_reset {
        return Err(missing("hostQueryReset"));
    }
    if !c.compute_timestamps {
        return Err(missing("timestamp queries on compute queues"));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn full() -> Capabilities {
        Capabilities {
            api_version: vk::API_VERSION_1_3,
            subgroup_stages: vk::ShaderStageFlags::COMPUTE,
            subgroup_operations: vk::SubgroupFeatureFlags::BASIC
                | vk::SubgroupFeatureFlags::VOTE
                | vk::SubgroupFeatureFlags::BALLOT
                | vk::SubgroupFeatureFlags::ARITHMETIC,
            shader_float64: true,
            scalar_block_layout: true,
            host_query_reset: true,
            compute_timestamps: true,
        }
    }

    #[test]
    fn a_device_lacking_a_feature_is_refused_naming_it() {
        assert!(check_capabilities(&full(), "dev").is_ok());
        type Edit = Box<dyn Fn(&mut Capabilities)>;
        let cases: [(Edit, &str); 6] = [
            (
                Box::new(|c| c.api_version = vk::API_VERSION_1_1),
                "Vulkan 1.2",
            ),
            (
                Box::new(|c| c.subgroup_stages = vk::ShaderStageFlags::FRAGMENT),
                "compute shaders",
            ),
            (
                Box::new(|c| {
                    c.subgroup_operations =
                        vk::SubgroupFeatureFlags::BASIC | vk::SubgroupFeatureFlags::VOTE
                }),
                "ballot",
            ),
            (Box::new(|c| c.shader_float64 = false), "shaderFloat64"),
            (
                Box::new(|c| c.scalar_block_layout = false),
                "scalarBlockLayout",
            ),
            (Box::new(|c| c.compute_timestamps = false), "timestamp"),
        ];
        for (edit, name) in cases {
            let mut c = full();
            edit(&mut c);
            let e = check_capabilities(&c, "Some GPU").unwrap_err().to_string();
            assert!(e.contains(name) && e.contains("Some GPU"), "{e}");
        }
    }
}
