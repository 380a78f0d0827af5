//! The driver's own ray tracing (VK_KHR_acceleration_structure and
//! VK_KHR_ray_tracing_pipeline), for one use only: a benchmark peer that traces the rays
//! pathregen's compute traversal traces, through the driver's acceleration structure
//! over the same triangles. A context has it only when opened with
//! `GpuOptions::ray_tracing` on a device that offers it ([`RayTracingSupport`]); the
//! renderer never uses it.
//!
//! What is here: the device query and limits, a bottom-level acceleration structure of
//! one opaque triangle geometry under a top-level one of one instance
//! ([`TriangleAccel`]), a ray-tracing pipeline of ray generation, miss and closest-hit
//! stages with its shader binding table ([`RayTracingKernel`]), its descriptor set
//! ([`RayTracingBindGroup`]) and [`Recorder::trace_rays`].

use super::commands::Recorder;
use super::context::{Context, Shared};
use super::resources::{allocate_addressable, Buffer};
use super::{GpuError, GpuResult, VkCall};
use ash::vk;
use std::ffi::CStr;
use std::sync::Arc;

/// The device extensions the driver's ray tracing needs (Vulkan 1.2 provides the rest:
/// descriptor indexing, buffer device address, SPIR-V 1.4).
pub(super) const EXTENSIONS: [&CStr; 3] = [
    ash::khr::acceleration_structure::NAME,
    ash::khr::ray_tracing_pipeline::NAME,
    ash::khr::deferred_host_operations::NAME,
];

/// Whether a context can use the driver's ray tracing.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum RayTracingSupport {
    /// The context was opened without `GpuOptions::ray_tracing`.
    NotRequested,
    /// The device lacks what is named (extensions or features).
    NotOffered { missing: String },
    /// Enabled; [`RayTracingLimits`] are the device's.
    Enabled,
}

/// The device's ray-tracing limits that the shader binding table, the builds and the
/// launches must respect.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RayTracingLimits {
    pub shader_group_handle_size: u32,
    pub shader_group_handle_alignment: u32,
    pub shader_group_base_alignment: u32,
    pub max_shader_group_stride: u32,
    pub max_ray_recursion_depth: u32,
    pub max_ray_dispatch_invocation_count: u32,
    pub min_scratch_offset_alignment: u32,
    /// vkCmdTraceRaysKHR's width and height limits (maxComputeWorkGroupCount ×
    /// maxComputeWorkGroupSize in x and y).
    pub max_launch: [u64; 2],
}

/// The extension loaders and limits of a context with ray tracing enabled.
pub(crate) struct RayTracingDevice {
    pub accel: ash::khr::acceleration_structure::Device,
    pub pipeline: ash::khr::ray_tracing_pipeline::Device,
    pub limits: RayTracingLimits,
}

/// What the device offers: its limits, or the missing extensions and features named.
pub(super) fn query_offer(
    instance: &ash::Instance,
    physical: vk::PhysicalDevice,
) -> Result<RayTracingLimits, String> {
    // SAFETY: physical belongs to instance; the pNext chains live across the calls.
    let available = unsafe { instance.enumerate_device_extension_properties(physical) }
        .map_err(|e| format!("(vkEnumerateDeviceExtensionProperties failed: {e})"))?;
    let mut missing: Vec<String> = EXTENSIONS
        .iter()
        .filter(|name| {
            !available
                .iter()
                .any(|e| e.extension_name_as_c_str() == Ok(**name))
        })
        .map(|name| name.to_string_lossy().into_owned())
        .collect();
    if !missing.is_empty() {
        return Err(missing.join(", "));
    }
    let mut accel = vk::PhysicalDeviceAccelerationStructureFeaturesKHR::default();
    let mut pipeline = vk::PhysicalDeviceRayTracingPipelineFeaturesKHR::default();
    let mut f12 = vk::PhysicalDeviceVulkan12Features::default();
    let mut f2 = vk::PhysicalDeviceFeatures2::default()
        .push_next(&mut accel)
        .push_next(&mut pipeline)
        .push_next(&mut f12);
    // SAFETY: as above.
    unsafe { instance.get_physical_device_features2(physical, &mut f2) };
    for (has, name) in [
        (accel.acceleration_structure, "accelerationStructure"),
        (pipeline.ray_tracing_pipeline, "rayTracingPipeline"),
        (f12.buffer_device_address, "bufferDeviceAddress"),
    ] {
        if has != vk::TRUE {
            missing.push(name.to_string());
        }
    }
    if !missing.is_empty() {
        return Err(missing.join(", "));
    }
    let mut rt = vk::PhysicalDeviceRayTracingPipelinePropertiesKHR::default();
    let mut asp = vk::PhysicalDeviceAccelerationStructurePropertiesKHR::default();
    let mut p2 = vk::PhysicalDeviceProperties2::default()
        .push_next(&mut rt)
        .push_next(&mut asp);
    // SAFETY: as above.
    unsafe { instance.get_physical_device_properties2(physical, &mut p2) };
    let l = p2.properties.limits;
    Ok(RayTracingLimits {
        shader_group_handle_size: rt.shader_group_handle_size,
        shader_group_handle_alignment: rt.shader_group_handle_alignment.max(1),
        shader_group_base_alignment: rt.shader_group_base_alignment.max(1),
        max_shader_group_stride: rt.max_shader_group_stride,
        max_ray_recursion_depth: rt.max_ray_recursion_depth,
        max_ray_dispatch_invocation_count: rt.max_ray_dispatch_invocation_count,
        min_scratch_offset_alignment: asp
            .min_acceleration_structure_scratch_offset_alignment
            .max(1),
        max_launch: [
            l.max_compute_work_group_count[0] as u64 * l.max_compute_work_group_size[0] as u64,
            l.max_compute_work_group_count[1] as u64 * l.max_compute_work_group_size[1] as u64,
        ],
    })
}

fn align_up(x: u64, alignment: u64) -> u64 {
    x.div_ceil(alignment) * alignment
}

/// Where the three records of the shader binding table lie, relative to a base that is
/// aligned to shaderGroupBaseAlignment: ray generation, miss and hit group, each one
/// record, each region starting at a multiple of shaderGroupBaseAlignment, each record
/// `stride` = the handle size rounded up to shaderGroupHandleAlignment (the raygen
/// region's size must equal its stride; VUID-vkCmdTraceRaysKHR-size-04023).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct SbtLayout {
    pub stride: u64,
    pub raygen: u64,
    pub miss: u64,
    pub hit: u64,
    /// Bytes from the base to the end of the hit record.
    pub size: u64,
}

pub(crate) fn sbt_layout(limits: &RayTracingLimits) -> GpuResult<SbtLayout> {
    let handle = limits.shader_group_handle_size as u64;
    let stride = align_up(handle, limits.shader_group_handle_alignment as u64);
    if stride > limits.max_shader_group_stride as u64 {
        return Err(GpuError::MissingFeature {
            device: "this device".into(),
            feature: format!(
                "a shader group stride of {stride} bytes (maxShaderGroupStride {})",
                limits.max_shader_group_stride
            ),
        });
    }
    let base = limits.shader_group_base_alignment as u64;
    let raygen = 0;
    let miss = align_up(raygen + stride, base);
    let hit = align_up(miss + stride, base);
    Ok(SbtLayout {
        stride,
        raygen,
        miss,
        hit,
        size: hit + stride,
    })
}

impl Context {
    /// Whether this context can use the driver's ray tracing.
    pub fn ray_tracing_support(&self) -> &RayTracingSupport {
        &self.ray_tracing_support
    }

    /// The device's ray-tracing limits, where ray tracing is enabled.
    pub fn ray_tracing_limits(&self) -> Option<RayTracingLimits> {
        self.shared.ray_tracing.as_ref().map(|r| r.limits)
    }

    fn ray_tracing_device(&self) -> GpuResult<&RayTracingDevice> {
        self.shared
            .ray_tracing
            .as_ref()
            .ok_or_else(|| GpuError::MissingFeature {
                device: self.info().name.clone(),
                feature: "the driver's ray tracing (VK_KHR_acceleration_structure, \
                          VK_KHR_ray_tracing_pipeline; GpuOptions::ray_tracing)"
                    .into(),
            })
    }

    /// A storage buffer initialised with `data` that can also be read by acceleration
    /// structure builds (ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY, a device
    /// address): the vertices of [`Self::build_triangle_accel`]. Needs ray tracing.
    pub fn create_accel_input_with<T: bytemuck::Pod>(
        &self,
        name: &str,
        data: &[T],
    ) -> GpuResult<Buffer> {
        self.ray_tracing_device()?;
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let buffer = allocate_addressable(
            &self.shared,
            name,
            bytes.len() as u64,
            vk::BufferUsageFlags::STORAGE_BUFFER
                | vk::BufferUsageFlags::TRANSFER_DST
                | vk::BufferUsageFlags::TRANSFER_SRC
                | vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR,
        )?;
        self.upload(&buffer, 0, bytes)?;
        Ok(buffer)
    }

    /// Builds the driver's acceleration structure of `triangle_count` triangles whose
    /// vertices `vertices` holds as three consecutive R32G32B32_SFLOAT positions per
    /// triangle, `vertex_stride` bytes apart (12 or more, a multiple of 4), in order,
    /// without an index buffer (a buffer of
    /// [`Self::create_accel_input_with`]): a bottom level of one opaque geometry, built
    /// PREFER_FAST_TRACE on the GPU, under a top level of one identity instance. The
    /// primitive index a hit reports is the triangle's place in `vertices`.
    pub fn build_triangle_accel(
        &self,
        name: &str,
        vertices: &Buffer,
        triangle_count: u32,
        vertex_stride: u64,
    ) -> GpuResult<TriangleAccel> {
        let rt = self.ray_tracing_device()?;
        let triangle_bytes = 3 * vertex_stride;
        let stride_ok = vertex_stride >= 12 && vertex_stride.is_multiple_of(4);
        if !stride_ok
            || triangle_count == 0
            || vertices.size() < triangle_count as u64 * triangle_bytes
        {
            return Err(GpuError::MissingFeature {
                device: self.info().name.clone(),
                feature: format!(
                    "an acceleration structure of {triangle_count} triangles from '{}' \
                     ({} bytes): at least one triangle, {triangle_bytes} bytes each \
                     (vertex stride {vertex_stride}: 12 or more, a multiple of 4)",
                    vertices.name(),
                    vertices.size()
                ),
            });
        }
        let triangles = vk::AccelerationStructureGeometryTrianglesDataKHR::default()
            .vertex_format(vk::Format::R32G32B32_SFLOAT)
            .vertex_data(vk::DeviceOrHostAddressConstKHR {
                device_address: vertices.device_address(),
            })
            .vertex_stride(vertex_stride)
            .max_vertex(triangle_count * 3 - 1)
            .index_type(vk::IndexType::NONE_KHR);
        let blas_geometry = [vk::AccelerationStructureGeometryKHR::default()
            .geometry_type(vk::GeometryTypeKHR::TRIANGLES)
            .geometry(vk::AccelerationStructureGeometryDataKHR { triangles })
            .flags(vk::GeometryFlagsKHR::OPAQUE)];
        let blas = AccelerationStructure::create(
            self,
            rt,
            &format!("{name} (bottom level)"),
            vk::AccelerationStructureTypeKHR::BOTTOM_LEVEL,
            &blas_geometry,
            triangle_count,
        )?;

        // One instance of the bottom level, identity transform, every mask bit, hit
        // group 0 (VkAccelerationStructureInstanceKHR, 64 bytes).
        let instance = InstanceRecord {
            transform: [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0],
            custom_index_and_mask: 0xff << 24,
            sbt_offset_and_flags: (vk::GeometryInstanceFlagsKHR::TRIANGLE_FACING_CULL_DISABLE
                .as_raw()
                & 0xff)
                << 24,
            blas_address: blas.address,
        };
        let instances = allocate_addressable(
            &self.shared,
            &format!("{name} (instances)"),
            std::mem::size_of::<InstanceRecord>() as u64,
            vk::BufferUsageFlags::TRANSFER_DST
                | vk::BufferUsageFlags::ACCELERATION_STRUCTURE_BUILD_INPUT_READ_ONLY_KHR,
        )?;
        if instances.device_address() & 15 != 0 {
            // VUID-vkCmdBuildAccelerationStructuresKHR-pInfos-03717.
            return Err(GpuError::MissingFeature {
                device: self.info().name.clone(),
                feature: "instance data aligned to 16 bytes".into(),
            });
        }
        self.upload(&instances, 0, bytemuck::bytes_of(&instance))?;
        let instance_data = vk::AccelerationStructureGeometryInstancesDataKHR::default()
            .array_of_pointers(false)
            .data(vk::DeviceOrHostAddressConstKHR {
                device_address: instances.device_address(),
            });
        let tlas_geometry = [vk::AccelerationStructureGeometryKHR::default()
            .geometry_type(vk::GeometryTypeKHR::INSTANCES)
            .geometry(vk::AccelerationStructureGeometryDataKHR {
                instances: instance_data,
            })
            .flags(vk::GeometryFlagsKHR::OPAQUE)];
        let tlas = AccelerationStructure::create(
            self,
            rt,
            &format!("{name} (top level)"),
            vk::AccelerationStructureTypeKHR::TOP_LEVEL,
            &tlas_geometry,
            1,
        )?;

        let blas_scope = format!("{name}: bottom-level build");
        let tlas_scope = format!("{name}: top-level build");
        let timings = self.submit(|rec| {
            // The uploads (transfer writes, earlier submissions) before the builds read
            // vertices and instances (SHADER_READ at the build stage, as the spec has
            // geometry reads synchronized).
            rec.memory_barrier(
                vk::PipelineStageFlags::TRANSFER,
                vk::AccessFlags::TRANSFER_WRITE,
                vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR,
                vk::AccessFlags::SHADER_READ,
            );
            rec.timed(&blas_scope, |rec| {
                blas.record_build(rec, rt, &blas_geometry)
            });
            // The top level reads the bottom level's build.
            rec.memory_barrier(
                vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR,
                vk::AccessFlags::ACCELERATION_STRUCTURE_WRITE_KHR,
                vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR,
                vk::AccessFlags::ACCELERATION_STRUCTURE_READ_KHR,
            );
            rec.timed(&tlas_scope, |rec| {
                tlas.record_build(rec, rt, &tlas_geometry)
            });
            // Ray tracing shaders read both.
            rec.memory_barrier(
                vk::PipelineStageFlags::ACCELERATION_STRUCTURE_BUILD_KHR,
                vk::AccessFlags::ACCELERATION_STRUCTURE_WRITE_KHR,
                vk::PipelineStageFlags::RAY_TRACING_SHADER_KHR,
                vk::AccessFlags::ACCELERATION_STRUCTURE_READ_KHR,
            );
            Ok(())
        })?;
        Ok(TriangleAccel {
            blas_build_ms: timings.ms(&blas_scope),
            tlas_build_ms: timings.ms(&tlas_scope),
            blas,
            tlas,
            _instances: instances,
        })
    }
}

/// VkAccelerationStructureInstanceKHR as plain data: a row-major 3x4 transform,
/// instanceCustomIndex (24 bits) | mask << 24, the hit group offset (24 bits) |
/// VkGeometryInstanceFlagsKHR << 24, and the bottom level's device address.
#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct InstanceRecord {
    transform: [f32; 12],
    custom_index_and_mask: u32,
    sbt_offset_and_flags: u32,
    blas_address: u64,
}
const _: () = assert!(
    std::mem::size_of::<InstanceRecord>() == 64
        && std::mem::size_of::<vk::AccelerationStructureInstanceKHR>() == 64
);

/// The driver's acceleration structure of a triangle list: the bottom level and the
/// top level of one instance that rays are traced against.
pub struct TriangleAccel {
    pub(crate) blas: AccelerationStructure,
    pub(crate) tlas: AccelerationStructure,
    /// GPU milliseconds of the two builds (timestamps around each build command).
    pub blas_build_ms: f64,
    pub tlas_build_ms: f64,
    _instances: Buffer,
}

impl TriangleAccel {
    /// Bytes of the bottom level's storage (as built, not compacted).
    pub fn blas_bytes(&self) -> u64 {
        self.blas.buffer.size()
    }
    pub fn tlas_bytes(&self) -> u64 {
        self.tlas.buffer.size()
    }
}

/// One acceleration structure, its storage and its build scratch buffer.
pub(crate) struct AccelerationStructure {
    shared: Arc<Shared>,
    pub(crate) raw: vk::AccelerationStructureKHR,
    buffer: Buffer,
    /// The build's scratch memory, kept as long as the structure.
    _scratch: Buffer,
    scratch_address: vk::DeviceAddress,
    ty: vk::AccelerationStructureTypeKHR,
    primitive_count: u32,
    address: vk::DeviceAddress,
}

const BUILD_FLAGS: vk::BuildAccelerationStructureFlagsKHR =
    vk::BuildAccelerationStructureFlagsKHR::PREFER_FAST_TRACE;

impl AccelerationStructure {
    /// Sizes and creates the structure (not built yet) for `geometry` of
    /// `primitive_count` primitives.
    fn create(
        ctx: &Context,
        rt: &RayTracingDevice,
        name: &str,
        ty: vk::AccelerationStructureTypeKHR,
        geometry: &[vk::AccelerationStructureGeometryKHR<'_>],
        primitive_count: u32,
    ) -> GpuResult<Self> {
        let info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
            .ty(ty)
            .flags(BUILD_FLAGS)
            .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
            .geometries(geometry);
        let mut sizes = vk::AccelerationStructureBuildSizesInfoKHR::default();
        // SAFETY: the device has VK_KHR_acceleration_structure enabled; `info` and the
        // geometry it points to live across the call (addresses are not read here).
        unsafe {
            rt.accel.get_acceleration_structure_build_sizes(
                vk::AccelerationStructureBuildTypeKHR::DEVICE,
                &info,
                &[primitive_count],
                &mut sizes,
            )
        };
        let buffer = allocate_addressable(
            &ctx.shared,
            name,
            sizes.acceleration_structure_size,
            vk::BufferUsageFlags::ACCELERATION_STRUCTURE_STORAGE_KHR,
        )?;
        // The scratch address must be a multiple of
        // minAccelerationStructureScratchOffsetAlignment: allocate that much more and
        // round the address up.
        let align = rt.limits.min_scratch_offset_alignment as u64;
        let scratch = allocate_addressable(
            &ctx.shared,
            &format!("{name} (scratch)"),
            sizes.build_scratch_size + align,
            vk::BufferUsageFlags::STORAGE_BUFFER,
        )?;
        let scratch_address = align_up(scratch.device_address(), align);
        let create = vk::AccelerationStructureCreateInfoKHR::default()
            .buffer(buffer.raw)
            .offset(0)
            .size(sizes.acceleration_structure_size)
            .ty(ty);
        // SAFETY: the buffer was created with ACCELERATION_STRUCTURE_STORAGE and holds
        // `size` bytes from offset 0 (a multiple of 256); destroyed in Drop before it.
        let raw = unsafe { rt.accel.create_acceleration_structure(&create, None) }
            .call("vkCreateAccelerationStructureKHR")?;
        ctx.shared.set_name(raw, name);
        // SAFETY: `raw` was just created on this device.
        let address = unsafe {
            rt.accel.get_acceleration_structure_device_address(
                &vk::AccelerationStructureDeviceAddressInfoKHR::default()
                    .acceleration_structure(raw),
            )
        };
        Ok(Self {
            shared: ctx.shared.clone(),
            raw,
            buffer,
            _scratch: scratch,
            scratch_address,
            ty,
            primitive_count,
            address,
        })
    }

    /// Records the build of this structure from `geometry` (the one it was sized for).
    fn record_build(
        &self,
        rec: &mut Recorder,
        rt: &RayTracingDevice,
        geometry: &[vk::AccelerationStructureGeometryKHR<'_>],
    ) {
        let info = vk::AccelerationStructureBuildGeometryInfoKHR::default()
            .ty(self.ty)
            .flags(BUILD_FLAGS)
            .mode(vk::BuildAccelerationStructureModeKHR::BUILD)
            .dst_acceleration_structure(self.raw)
            .geometries(geometry)
            .scratch_data(vk::DeviceOrHostAddressKHR {
                device_address: self.scratch_address,
            });
        let range = [vk::AccelerationStructureBuildRangeInfoKHR {
            primitive_count: self.primitive_count,
            primitive_offset: 0,
            first_vertex: 0,
            transform_offset: 0,
        }];
        // SAFETY: recording; one range per geometry (one geometry); the structure, its
        // scratch and the geometry buffers outlive the submission, which is waited on.
        unsafe {
            rt.accel
                .cmd_build_acceleration_structures(rec.cb, &[info], &[&range])
        };
    }
}

impl Drop for AccelerationStructure {
    fn drop(&mut self) {
        if let Some(rt) = &self.shared.ray_tracing {
            // SAFETY: no submission using the structure is in flight (all are waited
            // on); its buffer is dropped after this.
            unsafe { rt.accel.destroy_acceleration_structure(self.raw, None) };
        }
    }
}

/// The three SPIR-V stages of a [`RayTracingKernel`], each with entry point `main`.
#[derive(Clone, Copy)]
pub struct RayTracingShaders<'a> {
    pub ray_generation: &'a [u8],
    pub miss: &'a [u8],
    pub closest_hit: &'a [u8],
}

/// A ray-tracing pipeline of one ray generation, one miss and one triangle hit group
/// (closest hit only: opaque geometry runs no any-hit stage), reading storage buffers at
/// `bindings` and a top-level acceleration structure at `accel_binding` of set 0, with
/// push constants for the ray generation stage, and its shader binding table.
pub struct RayTracingKernel {
    shared: Arc<Shared>,
    pub(crate) raw: vk::Pipeline,
    pub(crate) layout: vk::PipelineLayout,
    set_layout: vk::DescriptorSetLayout,
    bindings: Vec<u32>,
    accel_binding: u32,
    pub(crate) push_constant_size: u32,
    /// Shader binding table regions: ray generation, miss, hit, callable (empty).
    pub(crate) regions: [vk::StridedDeviceAddressRegionKHR; 4],
    _sbt: Buffer,
    limits: RayTracingLimits,
    name: String,
}

const RT_STAGES: vk::ShaderStageFlags = vk::ShaderStageFlags::from_raw(
    vk::ShaderStageFlags::RAYGEN_KHR.as_raw()
        | vk::ShaderStageFlags::MISS_KHR.as_raw()
        | vk::ShaderStageFlags::CLOSEST_HIT_KHR.as_raw(),
);

impl RayTracingKernel {
    pub fn new(
        ctx: &Context,
        name: &str,
        shaders: RayTracingShaders<'_>,
        accel_binding: u32,
        bindings: &[u32],
        push_constant_size: u32,
    ) -> GpuResult<Self> {
        let rt = ctx.ray_tracing_device()?;
        let sbt = sbt_layout(&rt.limits)?;
        let d = &ctx.shared.device;
        let mut layout_bindings = super::resources::buffer_bindings(bindings, RT_STAGES);
        layout_bindings.push(
            vk::DescriptorSetLayoutBinding::default()
                .binding(accel_binding)
                .descriptor_type(vk::DescriptorType::ACCELERATION_STRUCTURE_KHR)
                .descriptor_count(1)
                .stage_flags(RT_STAGES),
        );
        let read = |stage: &str, spirv: &[u8]| {
            ash::util::read_spv(&mut std::io::Cursor::new(spirv))
                .map_err(|_| GpuError::InvalidSpirv(format!("{name} ({stage})")))
        };
        let codes = [
            read("ray generation", shaders.ray_generation)?,
            read("miss", shaders.miss)?,
            read("closest hit", shaders.closest_hit)?,
        ];
        // SAFETY: device alive; every object is destroyed in Drop or below on error.
        unsafe {
            let (set_layout, layout) = super::resources::create_layouts(
                d,
                &layout_bindings,
                vk::ShaderStageFlags::RAYGEN_KHR,
                push_constant_size,
            )?;
            let destroy_layouts = || {
                d.destroy_pipeline_layout(layout, None);
                d.destroy_descriptor_set_layout(set_layout, None);
            };
            let mut modules = Vec::new();
            for code in &codes {
                match d
                    .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(code), None)
                {
                    Ok(m) => modules.push(m),
                    Err(e) => {
                        for m in modules {
                            d.destroy_shader_module(m, None);
                        }
                        destroy_layouts();
                        return Err(GpuError::Vulkan {
                            call: "vkCreateShaderModule",
                            result: e,
                        });
                    }
                }
            }
            let stage = |flag, module| {
                vk::PipelineShaderStageCreateInfo::default()
                    .stage(flag)
                    .module(module)
                    .name(c"main")
            };
            let stages = [
                stage(vk::ShaderStageFlags::RAYGEN_KHR, modules[0]),
                stage(vk::ShaderStageFlags::MISS_KHR, modules[1]),
                stage(vk::ShaderStageFlags::CLOSEST_HIT_KHR, modules[2]),
            ];
            // Groups 0 (ray generation), 1 (miss), 2 (triangle hit group): every unused
            // shader index must be VK_SHADER_UNUSED_KHR (ash's default is 0).
            let group = |ty, general, closest_hit| {
                vk::RayTracingShaderGroupCreateInfoKHR::default()
                    .ty(ty)
                    .general_shader(general)
                    .closest_hit_shader(closest_hit)
                    .any_hit_shader(vk::SHADER_UNUSED_KHR)
                    .intersection_shader(vk::SHADER_UNUSED_KHR)
            };
            let groups = [
                group(
                    vk::RayTracingShaderGroupTypeKHR::GENERAL,
                    0,
                    vk::SHADER_UNUSED_KHR,
                ),
                group(
                    vk::RayTracingShaderGroupTypeKHR::GENERAL,
                    1,
                    vk::SHADER_UNUSED_KHR,
                ),
                group(
                    vk::RayTracingShaderGroupTypeKHR::TRIANGLES_HIT_GROUP,
                    vk::SHADER_UNUSED_KHR,
                    2,
                ),
            ];
            // No recursion: only the ray generation stage traces (depth 1, which every
            // device offers).
            let info = vk::RayTracingPipelineCreateInfoKHR::default()
                .stages(&stages)
                .groups(&groups)
                .max_pipeline_ray_recursion_depth(1)
                .layout(layout);
            let result = rt.pipeline.create_ray_tracing_pipelines(
                vk::DeferredOperationKHR::null(),
                vk::PipelineCache::null(),
                &[info],
                None,
            );
            for m in modules {
                d.destroy_shader_module(m, None);
            }
            let raw = match result {
                Ok(p) => p[0],
                Err((p, e)) => {
                    for pipeline in p {
                        if pipeline != vk::Pipeline::null() {
                            d.destroy_pipeline(pipeline, None);
                        }
                    }
                    destroy_layouts();
                    return Err(GpuError::Vulkan {
                        call: "vkCreateRayTracingPipelinesKHR",
                        result: e,
                    });
                }
            };
            ctx.shared.set_name(raw, name);
            ctx.shared.set_name(layout, name);
            let destroy_all = || {
                d.destroy_pipeline(raw, None);
                destroy_layouts();
            };
            let handle_size = rt.limits.shader_group_handle_size as usize;
            let handles = match rt.pipeline.get_ray_tracing_shader_group_handles(
                raw,
                0,
                groups.len() as u32,
                groups.len() * handle_size,
            ) {
                Ok(h) => h,
                Err(e) => {
                    destroy_all();
                    return Err(GpuError::Vulkan {
                        call: "vkGetRayTracingShaderGroupHandlesKHR",
                        result: e,
                    });
                }
            };
            // The table's base address must be a multiple of shaderGroupBaseAlignment:
            // allocate that much more and start at the first aligned byte.
            let base_alignment = rt.limits.shader_group_base_alignment as u64;
            let table = match allocate_addressable(
                &ctx.shared,
                &format!("{name} (shader binding table)"),
                sbt.size + base_alignment,
                vk::BufferUsageFlags::SHADER_BINDING_TABLE_KHR | vk::BufferUsageFlags::TRANSFER_DST,
            ) {
                Ok(t) => t,
                Err(e) => {
                    destroy_all();
                    return Err(e);
                }
            };
            let address = table.device_address();
            let base = align_up(address, base_alignment);
            let skip = base - address;
            let mut bytes = vec![0u8; (skip + sbt.size) as usize];
            for (group, offset) in [sbt.raygen, sbt.miss, sbt.hit].into_iter().enumerate() {
                let at = (skip + offset) as usize;
                bytes[at..at + handle_size]
                    .copy_from_slice(&handles[group * handle_size..(group + 1) * handle_size]);
            }
            if let Err(e) = ctx.upload(&table, 0, &bytes) {
                destroy_all();
                return Err(e);
            }
            let region = |offset: u64| vk::StridedDeviceAddressRegionKHR {
                device_address: base + offset,
                stride: sbt.stride,
                size: sbt.stride,
            };
            Ok(Self {
                shared: ctx.shared.clone(),
                raw,
                layout,
                set_layout,
                bindings: bindings.to_vec(),
                accel_binding,
                push_constant_size,
                regions: [
                    region(sbt.raygen),
                    region(sbt.miss),
                    region(sbt.hit),
                    vk::StridedDeviceAddressRegionKHR::default(),
                ],
                _sbt: table,
                limits: rt.limits,
                name: name.to_string(),
            })
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// The launch (width, height) that covers `count` rays, ray i at launch index
    /// (i % width, i / width), within the device's launch limits.
    pub fn launch_size(&self, count: u64) -> GpuResult<(u32, u32)> {
        launch_size(&self.limits, count).ok_or_else(|| GpuError::MissingFeature {
            device: "this device".into(),
            feature: format!(
                "a ray-tracing launch of {count} rays (maxRayDispatchInvocationCount {}, \
                 launch limits {:?})",
                self.limits.max_ray_dispatch_invocation_count, self.limits.max_launch
            ),
        })
    }

    /// Binds `buffers` (slot, buffer) and the top level of `accel`; every slot must be
    /// given.
    pub fn bind(
        &self,
        accel: &TriangleAccel,
        buffers: &[(u32, &Buffer)],
    ) -> GpuResult<RayTracingBindGroup> {
        RayTracingBindGroup::new(self, accel, buffers)
    }
}

/// (width, height) with width * height >= count, each within the launch limits and
/// their product within maxRayDispatchInvocationCount; None if impossible.
pub(crate) fn launch_size(limits: &RayTracingLimits, count: u64) -> Option<(u32, u32)> {
    let count = count.max(1);
    let max_w = limits.max_launch[0].min(u32::MAX as u64).max(1);
    let width = count.min(max_w);
    let height = count.div_ceil(width);
    let fits = height <= limits.max_launch[1]
        && width * height <= limits.max_ray_dispatch_invocation_count as u64;
    fits.then_some((width as u32, height as u32))
}

impl Drop for RayTracingKernel {
    fn drop(&mut self) {
        // SAFETY: no submission using this pipeline is in flight (all are waited on).
        unsafe {
            super::resources::destroy_pipeline(
                &self.shared.device,
                self.raw,
                self.layout,
                self.set_layout,
            )
        };
    }
}

/// The descriptor set of a [`RayTracingKernel`], in a pool of its own (the context's
/// pool holds storage buffers only, so that a device without ray tracing never sees an
/// acceleration-structure descriptor type).
pub struct RayTracingBindGroup {
    shared: Arc<Shared>,
    pool: vk::DescriptorPool,
    pub(crate) raw: vk::DescriptorSet,
    // Dropped after the pool (fields drop in order after Drop::drop).
    _descriptors: super::resources::BufferDescriptors,
}

impl RayTracingBindGroup {
    fn new(
        kernel: &RayTracingKernel,
        accel: &TriangleAccel,
        buffers: &[(u32, &Buffer)],
    ) -> GpuResult<Self> {
        let shared = kernel.shared.clone();
        let descriptors = super::resources::BufferDescriptors::new(
            &shared,
            kernel.name(),
            &kernel.bindings,
            buffers,
        )?;
        let d = &shared.device;
        // A pool of exactly this set: its buffers by descriptor type, and the structure.
        let mut sizes = vec![vk::DescriptorPoolSize {
            ty: vk::DescriptorType::ACCELERATION_STRUCTURE_KHR,
            descriptor_count: 1,
        }];
        for binding in super::resources::buffer_bindings(&kernel.bindings, RT_STAGES) {
            match sizes.iter_mut().find(|p| p.ty == binding.descriptor_type) {
                Some(p) => p.descriptor_count += 1,
                None => sizes.push(vk::DescriptorPoolSize {
                    ty: binding.descriptor_type,
                    descriptor_count: 1,
                }),
            }
        }
        // SAFETY: device alive; the pool (and the set with it) is destroyed in Drop or
        // below on error.
        unsafe {
            let pool = d
                .create_descriptor_pool(
                    &vk::DescriptorPoolCreateInfo::default()
                        .max_sets(1)
                        .pool_sizes(&sizes),
                    None,
                )
                .call("vkCreateDescriptorPool")?;
            let layouts = [kernel.set_layout];
            let raw = match d.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(pool)
                    .set_layouts(&layouts),
            ) {
                Ok(sets) => sets[0],
                Err(e) => {
                    d.destroy_descriptor_pool(pool, None);
                    return Err(GpuError::Vulkan {
                        call: "vkAllocateDescriptorSets",
                        result: e,
                    });
                }
            };
            let mut writes = descriptors.writes(raw, &kernel.bindings);
            let structures = [accel.tlas.raw];
            let mut accel_write = vk::WriteDescriptorSetAccelerationStructureKHR::default()
                .acceleration_structures(&structures);
            // The count is not set by push_next: one structure.
            let mut write = vk::WriteDescriptorSet::default()
                .dst_set(raw)
                .dst_binding(kernel.accel_binding)
                .descriptor_type(vk::DescriptorType::ACCELERATION_STRUCTURE_KHR)
                .push_next(&mut accel_write);
            write.descriptor_count = 1;
            writes.push(write);
            // SAFETY: every write refers to a live buffer or structure and to this set.
            d.update_descriptor_sets(&writes, &[]);
            shared.set_name(raw, kernel.name());
            shared.set_name(pool, kernel.name());
            Ok(Self {
                shared: shared.clone(),
                pool,
                raw,
                _descriptors: descriptors,
            })
        }
    }
}

impl Drop for RayTracingBindGroup {
    fn drop(&mut self) {
        // SAFETY: no submission using the set is in flight; destroying the pool frees it.
        unsafe { self.shared.device.destroy_descriptor_pool(self.pool, None) };
    }
}

impl Recorder<'_> {
    /// One execution and memory dependency from `src` to `dst`.
    pub(super) fn memory_barrier(
        &mut self,
        src_stage: vk::PipelineStageFlags,
        src_access: vk::AccessFlags,
        dst_stage: vk::PipelineStageFlags,
        dst_access: vk::AccessFlags,
    ) {
        let barrier = vk::MemoryBarrier::default()
            .src_access_mask(src_access)
            .dst_access_mask(dst_access);
        // SAFETY: recording a pipeline barrier has no resource lifetime requirements.
        unsafe {
            self.ctx.shared.device.cmd_pipeline_barrier(
                self.cb,
                src_stage,
                dst_stage,
                vk::DependencyFlags::empty(),
                &[barrier],
                &[],
                &[],
            )
        };
    }

    /// Launches `width` x `height` ray generation invocations of `kernel`, with a
    /// crash marker before and barriers on both sides, as `dispatch` does for compute:
    /// earlier compute, transfer and ray-tracing writes are visible to it, and its
    /// writes to what follows.
    pub fn trace_rays(
        &mut self,
        kernel: &RayTracingKernel,
        group: &RayTracingBindGroup,
        push: &[u8],
        width: u32,
        height: u32,
    ) -> GpuResult<()> {
        let rt = self
            .ctx
            .shared
            .ray_tracing
            .as_ref()
            .ok_or_else(|| GpuError::MissingFeature {
                device: self.ctx.info().name.clone(),
                feature: "the driver's ray tracing".into(),
            })?;
        debug_assert!(push.len() as u32 == kernel.push_constant_size);
        let all = vk::PipelineStageFlags::COMPUTE_SHADER
            | vk::PipelineStageFlags::TRANSFER
            | vk::PipelineStageFlags::RAY_TRACING_SHADER_KHR;
        let writes = vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE;
        let reads_writes = vk::AccessFlags::SHADER_READ
            | vk::AccessFlags::SHADER_WRITE
            | vk::AccessFlags::TRANSFER_READ
            | vk::AccessFlags::TRANSFER_WRITE;
        self.mark_dispatch(kernel.name());
        self.memory_barrier(all, writes, all, reads_writes);
        let [raygen, miss, hit, callable] = &kernel.regions;
        self.bind(
            vk::PipelineBindPoint::RAY_TRACING_KHR,
            vk::ShaderStageFlags::RAYGEN_KHR,
            (kernel.raw, kernel.layout, group.raw),
            push,
        );
        // SAFETY: recording; the pipeline, its table and the set outlive the
        // submission, which is waited on before `submit` returns.
        unsafe {
            if width > 0 && height > 0 {
                rt.pipeline
                    .cmd_trace_rays(self.cb, raygen, miss, hit, callable, width, height, 1);
            }
        }
        self.memory_barrier(all, writes, all, reads_writes);
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nvidia_like() -> RayTracingLimits {
        RayTracingLimits {
            shader_group_handle_size: 32,
            shader_group_handle_alignment: 32,
            shader_group_base_alignment: 64,
            max_shader_group_stride: 4096,
            max_ray_recursion_depth: 31,
            max_ray_dispatch_invocation_count: 1 << 30,
            min_scratch_offset_alignment: 128,
            max_launch: [(1u64 << 31) * 1024, 65535 * 1024],
        }
    }

    #[test]
    fn shader_binding_table_regions_respect_both_alignments() {
        for (handle, handle_align, base_align) in
            [(32, 32, 64), (32, 16, 64), (16, 32, 32), (24, 8, 256)]
        {
            let limits = RayTracingLimits {
                shader_group_handle_size: handle,
                shader_group_handle_alignment: handle_align,
                shader_group_base_alignment: base_align,
                ..nvidia_like()
            };
            let l = sbt_layout(&limits).unwrap();
            assert!(l.stride >= handle as u64, "{l:?}");
            assert_eq!(l.stride % handle_align as u64, 0, "{l:?}");
            for region in [l.raygen, l.miss, l.hit] {
                assert_eq!(region % base_align as u64, 0, "{l:?}");
            }
            assert!(
                l.miss >= l.raygen + l.stride && l.hit >= l.miss + l.stride,
                "{l:?}"
            );
            assert_eq!(l.size, l.hit + l.stride);
        }
        let too_wide = RayTracingLimits {
            max_shader_group_stride: 16,
            ..nvidia_like()
        };
        assert!(sbt_layout(&too_wide).is_err());
    }

    #[test]
    fn launches_cover_every_ray_within_the_limits() {
        let l = nvidia_like();
        assert_eq!(launch_size(&l, 1 << 23), Some((1 << 23, 1)));
        let narrow = RayTracingLimits {
            max_launch: [1000, 65535],
            ..l
        };
        assert_eq!(launch_size(&narrow, 2500), Some((1000, 3)));
        assert_eq!(launch_size(&narrow, 0), Some((1, 1)));
        let few = RayTracingLimits {
            max_ray_dispatch_invocation_count: 2048,
            ..narrow
        };
        assert_eq!(launch_size(&few, 2500), None);
    }
}
