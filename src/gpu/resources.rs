//! Buffers, compute kernels (pipelines with specialization constants) and bind groups
//! (descriptor sets). Each keeps its Vulkan handle in `raw` and a debug name.

use super::context::{Context, Shared};
use super::{GpuError, GpuResult, VkCall};
use ash::vk;
use std::sync::Arc;

/// A device-local storage buffer. Reads and writes go through staging copies.
pub struct Buffer {
    shared: Arc<Shared>,
    pub(crate) raw: vk::Buffer,
    memory: vk::DeviceMemory,
    size: u64,
    name: String,
}

impl Buffer {
    pub fn size(&self) -> u64 {
        self.size
    }
    /// The buffer's device address; only for buffers made by `allocate_addressable`.
    pub(crate) fn device_address(&self) -> vk::DeviceAddress {
        let info = vk::BufferDeviceAddressInfo::default().buffer(self.raw);
        // SAFETY: the buffer is alive and was created with SHADER_DEVICE_ADDRESS on a
        // device with bufferDeviceAddress enabled (allocate_addressable's contract).
        unsafe { self.shared.device.get_buffer_device_address(&info) }
    }
    pub fn name(&self) -> &str {
        &self.name
    }
}

impl Drop for Buffer {
    fn drop(&mut self) {
        // SAFETY: submissions are waited on before returning, so the GPU no longer
        // uses this buffer.
        unsafe {
            self.shared.device.destroy_buffer(self.raw, None);
            self.shared.device.free_memory(self.memory, None);
        }
    }
}

/// A host-visible staging buffer, mapped for its whole life.
pub(crate) struct Staging {
    pub buffer: Buffer,
    pub mapped: *mut u8,
}

impl Context {
    /// A buffer of `size` bytes (at least 16, one texel), device-local where possible,
    /// usable as a storage buffer, a uniform block or a uniform texel buffer.
    pub fn create_buffer(&self, name: &str, size: u64) -> GpuResult<Buffer> {
        let usage = vk::BufferUsageFlags::STORAGE_BUFFER
            | vk::BufferUsageFlags::UNIFORM_BUFFER
            | vk::BufferUsageFlags::UNIFORM_TEXEL_BUFFER
            | vk::BufferUsageFlags::TRANSFER_SRC
            | vk::BufferUsageFlags::TRANSFER_DST
            | vk::BufferUsageFlags::INDIRECT_BUFFER;
        self.allocate(
            name,
            size.max(TEXEL_BYTES),
            usage,
            vk::MemoryPropertyFlags::DEVICE_LOCAL,
        )
    }

    pub(crate) fn create_staging(&self, name: &str, size: u64) -> GpuResult<Staging> {
        Staging::create(&self.shared, name, size)
    }

    fn allocate(
        &self,
        name: &str,
        size: u64,
        usage: vk::BufferUsageFlags,
        wanted: vk::MemoryPropertyFlags,
    ) -> GpuResult<Buffer> {
        allocate(&self.shared, name, size, usage, wanted)
    }
}

impl Staging {
    /// A mapped host-visible buffer of `size` bytes (at least 4).
    pub(crate) fn create(shared: &Arc<Shared>, name: &str, size: u64) -> GpuResult<Staging> {
        let buffer = allocate(
            shared,
            name,
            size.max(4),
            vk::BufferUsageFlags::TRANSFER_SRC
                | vk::BufferUsageFlags::TRANSFER_DST
                | vk::BufferUsageFlags::STORAGE_BUFFER,
            vk::MemoryPropertyFlags::HOST_VISIBLE | vk::MemoryPropertyFlags::HOST_COHERENT,
        )?;
        // SAFETY: memory is host-visible, not mapped yet, and freed only with `buffer`.
        let mapped = unsafe {
            shared.device.map_memory(
                buffer.memory,
                0,
                vk::WHOLE_SIZE,
                vk::MemoryMapFlags::empty(),
            )
        }
        .call("vkMapMemory")? as *mut u8;
        Ok(Staging { buffer, mapped })
    }
}

fn allocate(
    shared: &Arc<Shared>,
    name: &str,
    size: u64,
    usage: vk::BufferUsageFlags,
    wanted: vk::MemoryPropertyFlags,
) -> GpuResult<Buffer> {
    allocate_with_flags(
        shared,
        name,
        size,
        usage,
        wanted,
        vk::MemoryAllocateFlags::empty(),
    )
}

/// A device-local buffer whose device address can be taken (`Buffer::device_address`):
/// `usage` plus SHADER_DEVICE_ADDRESS, its memory allocated with the DEVICE_ADDRESS
/// flag. Only for a device opened with bufferDeviceAddress (the driver's ray tracing).
pub(crate) fn allocate_addressable(
    shared: &Arc<Shared>,
    name: &str,
    size: u64,
    usage: vk::BufferUsageFlags,
) -> GpuResult<Buffer> {
    allocate_with_flags(
        shared,
        name,
        size.max(4),
        usage | vk::BufferUsageFlags::SHADER_DEVICE_ADDRESS,
        vk::MemoryPropertyFlags::DEVICE_LOCAL,
        vk::MemoryAllocateFlags::DEVICE_ADDRESS,
    )
}

fn allocate_with_flags(
    shared: &Arc<Shared>,
    name: &str,
    size: u64,
    usage: vk::BufferUsageFlags,
    wanted: vk::MemoryPropertyFlags,
    allocate_flags: vk::MemoryAllocateFlags,
) -> GpuResult<Buffer> {
    let d = &shared.device;
    let info = vk::BufferCreateInfo::default()
        .size(size)
        .usage(usage)
        .sharing_mode(vk::SharingMode::EXCLUSIVE);
    let oom = |_| GpuError::OutOfMemory {
        name: name.to_string(),
        bytes: size,
    };
    // SAFETY: device alive; on any error below the buffer is destroyed again.
    unsafe {
        let raw = d.create_buffer(&info, None).map_err(oom)?;
        let req = d.get_buffer_memory_requirements(raw);
        let Some(ty) = shared
            .memory_type(req.memory_type_bits, wanted)
            .or_else(|| {
                if wanted.contains(vk::MemoryPropertyFlags::HOST_VISIBLE) {
                    None
                } else {
                    shared.memory_type(req.memory_type_bits, vk::MemoryPropertyFlags::empty())
                }
            })
        else {
            d.destroy_buffer(raw, None);
            return Err(GpuError::OutOfMemory {
                name: format!("{name} (no suitable memory type)"),
                bytes: size,
            });
        };
        let mut flags_info = vk::MemoryAllocateFlagsInfo::default().flags(allocate_flags);
        let mut alloc = vk::MemoryAllocateInfo::default()
            .allocation_size(req.size)
            .memory_type_index(ty);
        if !allocate_flags.is_empty() {
            alloc = alloc.push_next(&mut flags_info);
        }
        let memory = match d.allocate_memory(&alloc, None) {
            Ok(m) => m,
            Err(_) => {
                d.destroy_buffer(raw, None);
                return Err(GpuError::OutOfMemory {
                    name: name.to_string(),
                    bytes: size,
                });
            }
        };
        if let Err(e) = d.bind_buffer_memory(raw, memory, 0) {
            d.destroy_buffer(raw, None);
            d.free_memory(memory, None);
            return Err(GpuError::Vulkan {
                call: "vkBindBufferMemory",
                result: e,
            });
        }
        shared.set_name(raw, name);
        shared.set_name(memory, name);
        Ok(Buffer {
            shared: shared.clone(),
            raw,
            memory,
            size,
            name: name.to_string(),
        })
    }
}

impl Context {
    /// A storage buffer initialised with `data`.
    pub fn create_buffer_with<T: bytemuck::Pod>(
        &self,
        name: &str,
        data: &[T],
    ) -> GpuResult<Buffer> {
        let bytes: &[u8] = bytemuck::cast_slice(data);
        let buffer = self.create_buffer(name, bytes.len() as u64)?;
        if !bytes.is_empty() {
            self.upload(&buffer, 0, bytes)?;
        }
        Ok(buffer)
    }
}

/// Marks a binding slot, in a kernel's list of bindings, as a uniform block rather than
/// a storage buffer: for small read-only data every invocation reads alike (per-frame
/// parameters). A GPU reads it through its constant cache; llvmpipe loads a uniform
/// block's word once for its 8 lanes, where it loads a storage buffer lane by lane (the
/// frame parameters as a storage buffer cost PR 13% more time on the Cornell box,
/// docs/results/lavapipe/cpu-peer). Buffers are bound to the plain slot.
pub const fn uniform_block(slot: u32) -> u32 {
    slot | UNIFORM_BLOCK
}

const UNIFORM_BLOCK: u32 = 1 << 31;

/// Marks a binding slot as a uniform texel buffer of uvec4 texels (R32G32B32A32_UINT,
/// `usamplerBuffer` in GLSL) rather than a storage buffer: for large read-only arrays on
/// devices where `Context::texel_reads` is set. Bind groups make the buffer view.
pub const fn texel_buffer(slot: u32) -> u32 {
    slot | TEXEL_BUFFER
}

const TEXEL_BUFFER: u32 = 1 << 30;

/// Bytes of one texel of a [`texel_buffer`] (R32G32B32A32_UINT).
const TEXEL_BYTES: u64 = 16;

/// The slot and descriptor type of an entry of a kernel's bindings (see [`uniform_block`]
/// and [`texel_buffer`]).
fn slot_and_type(binding: u32) -> (u32, vk::DescriptorType) {
    if binding & UNIFORM_BLOCK != 0 {
        (binding & !UNIFORM_BLOCK, vk::DescriptorType::UNIFORM_BUFFER)
    } else if binding & TEXEL_BUFFER != 0 {
        (
            binding & !TEXEL_BUFFER,
            vk::DescriptorType::UNIFORM_TEXEL_BUFFER,
        )
    } else {
        (binding, vk::DescriptorType::STORAGE_BUFFER)
    }
}

/// A compute pipeline with its descriptor-set layout (set 0: storage buffers, and uniform
/// blocks where marked by [`uniform_block`]) and push-constant range.
pub struct Kernel {
    pub(crate) shared: Arc<Shared>,
    pub(crate) raw: vk::Pipeline,
    pub(crate) layout: vk::PipelineLayout,
    pub(crate) set_layout: vk::DescriptorSetLayout,
    bindings: Vec<u32>,
    pub(crate) push_constant_size: u32,
    name: String,
}

impl Kernel {
    /// Builds `spirv` (entry point `main`) with buffers at `bindings` (storage buffers, or
    /// uniform blocks where marked by [`uniform_block`]),
    /// `push_constant_size` bytes of push constants and 32-bit specialization constants
    /// `specialization[i]` for constant_id i.
    pub fn new(
        ctx: &Context,
        name: &str,
        spirv: &[u8],
        bindings: &[u32],
        push_constant_size: u32,
        specialization: &[u32],
    ) -> GpuResult<Self> {
        let words = ash::util::read_spv(&mut std::io::Cursor::new(spirv))
            .map_err(|_| GpuError::InvalidSpirv(name.to_string()))?;
        let d = &ctx.shared.device;
        let layout_bindings = buffer_bindings(bindings, vk::ShaderStageFlags::COMPUTE);
        // SAFETY: device alive; every object is destroyed in Drop (or below on error).
        unsafe {
            let module = d
                .create_shader_module(&vk::ShaderModuleCreateInfo::default().code(&words), None)
                .call("vkCreateShaderModule")?;
            let (set_layout, layout) = create_layouts(
                d,
                &layout_bindings,
                vk::ShaderStageFlags::COMPUTE,
                push_constant_size,
            )?;
            let entries: Vec<_> = (0..specialization.len() as u32)
                .map(|i| vk::SpecializationMapEntry {
                    constant_id: i,
                    offset: i * 4,
                    size: 4,
                })
                .collect();
            let data: &[u8] = bytemuck::cast_slice(specialization);
            let spec = vk::SpecializationInfo::default()
                .map_entries(&entries)
                .data(data);
            let stage = vk::PipelineShaderStageCreateInfo::default()
                .stage(vk::ShaderStageFlags::COMPUTE)
                .module(module)
                .name(c"main")
                .specialization_info(&spec);
            let mut info = vk::ComputePipelineCreateInfo::default()
                .stage(stage)
                .layout(layout);
            if ctx.shared.pipeline_executables.is_some() {
                info = info.flags(vk::PipelineCreateFlags::CAPTURE_STATISTICS_KHR);
            }
            let result = d.create_compute_pipelines(vk::PipelineCache::null(), &[info], None);
            d.destroy_shader_module(module, None);
            let raw = match result {
                Ok(p) => p[0],
                Err((_, e)) => {
                    d.destroy_pipeline_layout(layout, None);
                    d.destroy_descriptor_set_layout(set_layout, None);
                    return Err(GpuError::Vulkan {
                        call: "vkCreateComputePipelines",
                        result: e,
                    });
                }
            };
            ctx.shared.set_name(raw, name);
            ctx.shared.set_name(layout, name);
            Ok(Self {
                shared: ctx.shared.clone(),
                raw,
                layout,
                set_layout,
                bindings: bindings.to_vec(),
                push_constant_size,
                name: name.to_string(),
            })
        }
    }

    pub fn name(&self) -> &str {
        &self.name
    }
}

impl Drop for Kernel {
    fn drop(&mut self) {
        // SAFETY: no submission using this pipeline is in flight (all are waited on).
        unsafe { destroy_pipeline(&self.shared.device, self.raw, self.layout, self.set_layout) };
    }
}

/// The descriptor-set layout of `bindings`, and a pipeline layout of that one set with
/// `push_constant_size` bytes of push constants for `stages` (none if 0). Nothing is
/// left behind on an error.
///
/// # Safety
/// `device` must be alive.
pub(super) unsafe fn create_layouts(
    device: &ash::Device,
    bindings: &[vk::DescriptorSetLayoutBinding],
    stages: vk::ShaderStageFlags,
    push_constant_size: u32,
) -> GpuResult<(vk::DescriptorSetLayout, vk::PipelineLayout)> {
    // SAFETY: the device is alive (the caller's guarantee); the set layout is destroyed
    // again if the pipeline layout cannot be made.
    unsafe {
        let set_layout = device
            .create_descriptor_set_layout(
                &vk::DescriptorSetLayoutCreateInfo::default().bindings(bindings),
                None,
            )
            .call("vkCreateDescriptorSetLayout")?;
        let ranges = [vk::PushConstantRange {
            stage_flags: stages,
            offset: 0,
            size: push_constant_size,
        }];
        let set_layouts = [set_layout];
        let mut info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
        if push_constant_size > 0 {
            info = info.push_constant_ranges(&ranges);
        }
        match device.create_pipeline_layout(&info, None) {
            Ok(layout) => Ok((set_layout, layout)),
            Err(result) => {
                device.destroy_descriptor_set_layout(set_layout, None);
                Err(GpuError::Vulkan {
                    call: "vkCreatePipelineLayout",
                    result,
                })
            }
        }
    }
}

/// The buffer of each of a kernel's `bindings`, in their order, from `buffers` (slot,
/// buffer); an error naming the slots no buffer was given for.
pub(super) fn bound_buffers<'a>(
    kernel: &str,
    bindings: &[u32],
    buffers: &[(u32, &'a Buffer)],
) -> GpuResult<Vec<&'a Buffer>> {
    let slots: Vec<u32> = bindings.iter().map(|&b| slot_and_type(b).0).collect();
    let found: Vec<Option<&Buffer>> = slots
        .iter()
        .map(|b| {
            buffers
                .iter()
                .find(|(slot, _)| slot == b)
                .map(|(_, buf)| *buf)
        })
        .collect();
    let missing: Vec<u32> = slots
        .iter()
        .zip(&found)
        .filter(|(_, f)| f.is_none())
        .map(|(b, _)| *b)
        .collect();
    if !missing.is_empty() {
        return Err(GpuError::UnboundBindings {
            kernel: kernel.to_string(),
            missing,
        });
    }
    Ok(found.into_iter().flatten().collect())
}

/// The descriptors of a kernel's bound buffers: a whole-buffer info for each, and a
/// buffer view for each [`texel_buffer`] binding (null elsewhere). Owns the views.
pub(super) struct BufferDescriptors {
    shared: Arc<Shared>,
    pub infos: Vec<[vk::DescriptorBufferInfo; 1]>,
    pub views: Vec<[vk::BufferView; 1]>,
}

impl BufferDescriptors {
    /// The descriptors of `bindings` from `buffers` (slot, buffer): errors if a slot has
    /// no buffer, or a texel buffer more texels than the device allows.
    pub fn new(
        shared: &Arc<Shared>,
        kernel: &str,
        bindings: &[u32],
        buffers: &[(u32, &Buffer)],
    ) -> GpuResult<Self> {
        let max_texels = shared.max_texel_buffer_elements;
        let bound = bound_buffers(kernel, bindings, buffers)?;
        let mut out = Self {
            shared: shared.clone(),
            infos: Vec::with_capacity(bound.len()),
            views: Vec::with_capacity(bound.len()),
        };
        for (&binding, buffer) in bindings.iter().zip(bound) {
            out.infos.push([vk::DescriptorBufferInfo {
                buffer: buffer.raw,
                offset: 0,
                range: vk::WHOLE_SIZE,
            }]);
            let mut view = vk::BufferView::null();
            if slot_and_type(binding).1 == vk::DescriptorType::UNIFORM_TEXEL_BUFFER {
                // create_buffer makes every buffer at least one texel long.
                let texels = buffer.size / TEXEL_BYTES;
                if texels > max_texels {
                    return Err(GpuError::TooManyTexels {
                        buffer: buffer.name.clone(),
                        texels,
                        max: max_texels,
                    });
                }
                let info = vk::BufferViewCreateInfo::default()
                    .buffer(buffer.raw)
                    .format(vk::Format::R32G32B32A32_UINT)
                    .offset(0)
                    .range(texels * TEXEL_BYTES);
                // SAFETY: the buffer is alive and has UNIFORM_TEXEL_BUFFER usage
                // (create_buffer); the view is destroyed with `out`.
                view = unsafe { shared.device.create_buffer_view(&info, None) }
                    .call("vkCreateBufferView")?;
            }
            out.views.push([view]);
        }
        Ok(out)
    }

    /// The writes of these descriptors into descriptor set `set`.
    pub fn writes(
        &self,
        set: vk::DescriptorSet,
        bindings: &[u32],
    ) -> Vec<vk::WriteDescriptorSet<'_>> {
        bindings
            .iter()
            .zip(self.infos.iter().zip(&self.views))
            .map(|(&b, (info, view))| {
                let (slot, ty) = slot_and_type(b);
                let write = vk::WriteDescriptorSet::default()
                    .dst_set(set)
                    .dst_binding(slot)
                    .descriptor_type(ty);
                if ty == vk::DescriptorType::UNIFORM_TEXEL_BUFFER {
                    write.texel_buffer_view(view)
                } else {
                    write.buffer_info(info)
                }
            })
            .collect()
    }
}

impl Drop for BufferDescriptors {
    fn drop(&mut self) {
        for &[view] in &self.views {
            if view != vk::BufferView::null() {
                // SAFETY: no submission using a set written with this view is in flight
                // (the set's owner drops it first and submissions are waited on).
                unsafe { self.shared.device.destroy_buffer_view(view, None) };
            }
        }
    }
}

/// One layout binding per entry of `bindings` (a storage buffer, or a uniform block or
/// texel buffer where marked by [`uniform_block`] or [`texel_buffer`]), seen by `stages`.
pub(super) fn buffer_bindings(
    bindings: &[u32],
    stages: vk::ShaderStageFlags,
) -> Vec<vk::DescriptorSetLayoutBinding<'static>> {
    bindings
        .iter()
        .map(|&b| {
            let (slot, ty) = slot_and_type(b);
            vk::DescriptorSetLayoutBinding::default()
                .binding(slot)
                .descriptor_type(ty)
                .descriptor_count(1)
                .stage_flags(stages)
        })
        .collect()
}

/// Destroys a pipeline with its pipeline and descriptor-set layouts (compute or ray
/// tracing).
///
/// # Safety
/// No submission using them may be in flight.
pub(super) unsafe fn destroy_pipeline(
    device: &ash::Device,
    pipeline: vk::Pipeline,
    layout: vk::PipelineLayout,
    set_layout: vk::DescriptorSetLayout,
) {
    // SAFETY: the caller guarantees nothing in flight uses them.
    unsafe {
        device.destroy_pipeline(pipeline, None);
        device.destroy_pipeline_layout(layout, None);
        device.destroy_descriptor_set_layout(set_layout, None);
    }
}

/// A descriptor set binding buffers to a kernel's slots.
pub struct BindGroup {
    shared: Arc<Shared>,
    pub(crate) raw: vk::DescriptorSet,
    // Dropped after the set is freed (fields drop in order after Drop::drop).
    _descriptors: BufferDescriptors,
}

impl Context {
    /// Binds `buffers` (slot, buffer) for `kernel`; every slot of the kernel must be given.
    pub fn bind_group(&self, kernel: &Kernel, buffers: &[(u32, &Buffer)]) -> GpuResult<BindGroup> {
        let d = &self.shared.device;
        let layouts = [kernel.set_layout];
        // SAFETY: pool and layout are alive; the set is freed in Drop.
        let raw = unsafe {
            d.allocate_descriptor_sets(
                &vk::DescriptorSetAllocateInfo::default()
                    .descriptor_pool(self.shared.descriptor_pool)
                    .set_layouts(&layouts),
            )
        }
        .call("vkAllocateDescriptorSets")?[0];
        let descriptors =
            match BufferDescriptors::new(&self.shared, kernel.name(), &kernel.bindings, buffers) {
                Ok(d) => d,
                Err(e) => {
                    // SAFETY: the set was just allocated from this pool and is unused.
                    unsafe {
                        let _ = d.free_descriptor_sets(self.shared.descriptor_pool, &[raw]);
                    }
                    return Err(e);
                }
            };
        let writes = descriptors.writes(raw, &kernel.bindings);
        // SAFETY: every write refers to a live buffer or view and to this set.
        unsafe { d.update_descriptor_sets(&writes, &[]) };
        drop(writes);
        self.shared.set_name(raw, kernel.name());
        Ok(BindGroup {
            shared: self.shared.clone(),
            raw,
            _descriptors: descriptors,
        })
    }
}

impl Drop for BindGroup {
    fn drop(&mut self) {
        // SAFETY: no submission using this set is in flight.
        unsafe {
            let _ = self
                .shared
                .device
                .free_descriptor_sets(self.shared.descriptor_pool, &[self.raw]);
        }
    }
}

/// A host-visible buffer that a submission copies device data into, mapped for reading
/// without another submission (per-chunk counters).
pub struct Readback {
    staging: Staging,
}

impl Context {
    pub fn create_readback(&self, name: &str, size: u64) -> GpuResult<Readback> {
        Ok(Readback {
            staging: self.create_staging(name, size)?,
        })
    }
}

impl Readback {
    pub(crate) fn raw(&self) -> vk::Buffer {
        self.staging.buffer.raw
    }
    pub fn size(&self) -> u64 {
        self.staging.buffer.size()
    }
    /// The contents as `T`s. Valid after the submission that copied into it returned.
    pub fn read<T: bytemuck::Pod>(&self) -> Vec<T> {
        let n = self.size() as usize;
        let mut bytes = vec![0u8; n];
        // SAFETY: the mapping is `n` bytes long and coherent; submissions are waited on
        // before `submit` returns, so no GPU write is in flight.
        unsafe { std::ptr::copy_nonoverlapping(self.staging.mapped, bytes.as_mut_ptr(), n) };
        let k = n / std::mem::size_of::<T>();
        bytemuck::pod_collect_to_vec(&bytes[..k * std::mem::size_of::<T>()])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_uniform_block_keeps_its_slot_and_changes_only_the_descriptor_type() {
        for slot in [0, 1, 24, 40] {
            assert_eq!(
                slot_and_type(slot),
                (slot, vk::DescriptorType::STORAGE_BUFFER)
            );
            assert_eq!(
                slot_and_type(uniform_block(slot)),
                (slot, vk::DescriptorType::UNIFORM_BUFFER)
            );
        }
        let layout = buffer_bindings(&[uniform_block(0), 1], vk::ShaderStageFlags::COMPUTE);
        assert_eq!(
            layout
                .iter()
                .map(|b| (b.binding, b.descriptor_type))
                .collect::<Vec<_>>(),
            [
                (0, vk::DescriptorType::UNIFORM_BUFFER),
                (1, vk::DescriptorType::STORAGE_BUFFER)
            ]
        );
    }
}
