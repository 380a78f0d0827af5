//! Showing frames in a window: the surface, the swapchain (recreated on resize, absent
//! while the window has zero size), acquire and present, and the copy of an 8-bit
//! sRGB-encoded RGBA frame into the acquired swapchain image.
//!
//! The frame reaches the swapchain by a buffer-to-image copy from a host-visible
//! staging buffer: the swapchain is a UNORM or SRGB 8-bit format with the
//! SRGB_NONLINEAR colour space, and a copy moves bytes unconverted, so bytes encoded
//! to sRGB on the host display correctly in either format. No graphics pipeline.

use super::context::{Context, Shared};
use super::resources::Staging;
use super::{GpuError, GpuResult, VkCall};
use ash::vk;
use raw_window_handle::{HasDisplayHandle, HasWindowHandle};
use std::sync::Arc;

/// What a window must offer to be presented to (winit's `Window` does).
pub trait WindowHandles: HasWindowHandle + HasDisplayHandle + Send + Sync {}
impl<T: HasWindowHandle + HasDisplayHandle + Send + Sync + ?Sized> WindowHandles for T {}

/// Whether a frame reached the window.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PresentOutcome {
    /// Shown.
    Presented,
    /// Not shown: the swapchain no longer matches the window (or is absent because the
    /// window has zero size); call [`Presenter::resize`] with the window's size.
    NeedsResize,
}

/// A window's surface and swapchain, presenting on the context's queue.
pub struct Presenter {
    shared: Arc<Shared>,
    queue: vk::Queue,
    physical: vk::PhysicalDevice,
    surface_loader: ash::khr::surface::Instance,
    swapchain_loader: ash::khr::swapchain::Device,
    surface: vk::SurfaceKHR,
    /// Null while the window has zero size.
    swapchain: vk::SwapchainKHR,
    images: Vec<vk::Image>,
    /// Signalled by the copy into image i, waited on by its present (one per image,
    /// so a semaphore is reused only once its image has been acquired again).
    copied: Vec<vk::Semaphore>,
    acquired: vk::Semaphore,
    format: vk::SurfaceFormatKHR,
    extent: vk::Extent2D,
    command_pool: vk::CommandPool,
    command_buffer: vk::CommandBuffer,
    fence: vk::Fence,
    staging: Option<Staging>,
    /// Kept alive until the surface is destroyed (in Drop, before this field goes).
    _window: Arc<dyn WindowHandles>,
}

impl Presenter {
    /// Creates the window's surface and a swapchain of `width` x `height` (or the
    /// surface's own extent, where it dictates one). The context must come from
    /// [`Context::with_display`] for the window's display.
    pub fn new(
        ctx: &Context,
        window: Arc<dyn WindowHandles>,
        width: u32,
        height: u32,
    ) -> GpuResult<Self> {
        if !ctx.presentable {
            return Err(GpuError::MissingFeature {
                device: ctx.info().name.clone(),
                feature: "presentation (the context was opened without a display)".into(),
            });
        }
        let shared = ctx.shared.clone();
        let handle_error = |e: raw_window_handle::HandleError| GpuError::Window(e.to_string());
        let display = window.display_handle().map_err(handle_error)?.as_raw();
        let raw_window = window.window_handle().map_err(handle_error)?.as_raw();
        // SAFETY: the handles are valid now and `window` is kept alive in the Presenter
        // until after the surface is destroyed in Drop.
        let surface = unsafe {
            ash_window::create_surface(&shared.entry, &shared.instance, display, raw_window, None)
        }
        .call("vkCreateSurfaceKHR")?;
        let surface_loader = ash::khr::surface::Instance::new(&shared.entry, &shared.instance);
        let swapchain_loader = ash::khr::swapchain::Device::new(&shared.instance, &shared.device);
        // From here on Drop cleans up whatever was created.
        let mut p = Presenter {
            shared,
            queue: ctx.queue,
            physical: ctx.physical,
            surface_loader,
            swapchain_loader,
            surface,
            swapchain: vk::SwapchainKHR::null(),
            images: Vec::new(),
            copied: Vec::new(),
            acquired: vk::Semaphore::null(),
            format: vk::SurfaceFormatKHR::default(),
            extent: vk::Extent2D::default(),
            command_pool: vk::CommandPool::null(),
            command_buffer: vk::CommandBuffer::null(),
            fence: vk::Fence::null(),
            staging: None,
            _window: window,
        };
        // SAFETY: physical and surface belong to this instance.
        let supported = unsafe {
            p.surface_loader.get_physical_device_surface_support(
                p.physical,
                ctx.queue_family,
                p.surface,
            )
        }
        .call("vkGetPhysicalDeviceSurfaceSupportKHR")?;
        if !supported {
            return Err(GpuError::MissingFeature {
                device: ctx.info().name.clone(),
                feature: "presentation from its compute queue to this window".into(),
            });
        }
        p.format = choose_format(&p)?;
        let d = &p.shared.device;
        // SAFETY: the device is alive; these objects are destroyed in Drop.
        unsafe {
            p.command_pool = d
                .create_command_pool(
                    &vk::CommandPoolCreateInfo::default()
                        .queue_family_index(ctx.queue_family)
                        .flags(vk::CommandPoolCreateFlags::RESET_COMMAND_BUFFER),
                    None,
                )
                .call("vkCreateCommandPool")?;
            p.command_buffer = d
                .allocate_command_buffers(
                    &vk::CommandBufferAllocateInfo::default()
                        .command_pool(p.command_pool)
                        .level(vk::CommandBufferLevel::PRIMARY)
                        .command_buffer_count(1),
                )
                .call("vkAllocateCommandBuffers")?[0];
            p.fence = d
                .create_fence(&vk::FenceCreateInfo::default(), None)
                .call("vkCreateFence")?;
            p.acquired = d
                .create_semaphore(&vk::SemaphoreCreateInfo::default(), None)
                .call("vkCreateSemaphore")?;
        }
        p.shared
            .set_name(p.command_buffer, "present command buffer");
        p.shared.set_name(p.acquired, "swapchain image acquired");
        p.resize(width, height)?;
        Ok(p)
    }

    /// The swapchain's size; (0, 0) while the window has zero size.
    pub fn extent(&self) -> (u32, u32) {
        (self.extent.width, self.extent.height)
    }

    /// Recreates the swapchain for a window of `width` x `height` and returns its
    /// extent; a zero-sized window (minimized) leaves no swapchain and returns (0, 0).
    pub fn resize(&mut self, width: u32, height: u32) -> GpuResult<(u32, u32)> {
        let shared = self.shared.clone();
        let d = &shared.device;
        // SAFETY: waiting for idle makes sure no submitted copy still uses the old
        // swapchain's images or semaphores.
        unsafe { d.device_wait_idle() }.call("vkDeviceWaitIdle")?;
        // SAFETY: physical and surface belong to this instance.
        let caps = unsafe {
            self.surface_loader
                .get_physical_device_surface_capabilities(self.physical, self.surface)
        }
        .call("vkGetPhysicalDeviceSurfaceCapabilitiesKHR")?;
        let extent = if caps.current_extent.width == u32::MAX {
            vk::Extent2D {
                width: width.clamp(caps.min_image_extent.width, caps.max_image_extent.width),
                height: height.clamp(caps.min_image_extent.height, caps.max_image_extent.height),
            }
        } else {
            caps.current_extent
        };
        let old = self.swapchain;
        let zero = width == 0 || height == 0 || extent.width == 0 || extent.height == 0;
        if zero {
            self.destroy_swapchain();
            return Ok((0, 0));
        }
        if !caps
            .supported_usage_flags
            .contains(vk::ImageUsageFlags::TRANSFER_DST)
        {
            return Err(GpuError::MissingFeature {
                device: "the window surface".into(),
                feature: "swapchain images usable as copy destinations".into(),
            });
        }
        // SAFETY: plain query on live handles.
        let modes = unsafe {
            self.surface_loader
                .get_physical_device_surface_present_modes(self.physical, self.surface)
        }
        .call("vkGetPhysicalDeviceSurfacePresentModesKHR")?;
        // A progressive render presents when it has something new: no need to wait for
        // vertical blanks, but FIFO is the one mode every surface has.
        let present_mode = [vk::PresentModeKHR::MAILBOX, vk::PresentModeKHR::IMMEDIATE]
            .into_iter()
            .find(|m| modes.contains(m))
            .unwrap_or(vk::PresentModeKHR::FIFO);
        let mut image_count = caps.min_image_count + 1;
        if caps.max_image_count > 0 {
            image_count = image_count.min(caps.max_image_count);
        }
        let composite_alpha = [
            vk::CompositeAlphaFlagsKHR::OPAQUE,
            vk::CompositeAlphaFlagsKHR::INHERIT,
            vk::CompositeAlphaFlagsKHR::PRE_MULTIPLIED,
            vk::CompositeAlphaFlagsKHR::POST_MULTIPLIED,
        ]
        .into_iter()
        .find(|&a| caps.supported_composite_alpha.contains(a))
        .unwrap_or(vk::CompositeAlphaFlagsKHR::OPAQUE);
        let info = vk::SwapchainCreateInfoKHR::default()
            .surface(self.surface)
            .min_image_count(image_count)
            .image_format(self.format.format)
            .image_color_space(self.format.color_space)
            .image_extent(extent)
            .image_array_layers(1)
            .image_usage(vk::ImageUsageFlags::TRANSFER_DST)
            .image_sharing_mode(vk::SharingMode::EXCLUSIVE)
            .pre_transform(caps.current_transform)
            .composite_alpha(composite_alpha)
            .present_mode(present_mode)
            .clipped(true)
            .old_swapchain(old);
        // SAFETY: the surface is alive; `old` (possibly null) is retired by this call and
        // destroyed below, after the device went idle above.
        let swapchain = unsafe { self.swapchain_loader.create_swapchain(&info, None) }
            .call("vkCreateSwapchainKHR")?;
        self.destroy_swapchain();
        self.swapchain = swapchain;
        self.shared.set_name(swapchain, "swapchain");
        // SAFETY: the swapchain was just created on this device.
        self.images = unsafe { self.swapchain_loader.get_swapchain_images(swapchain) }
            .call("vkGetSwapchainImagesKHR")?;
        for (i, &image) in self.images.iter().enumerate() {
            // SAFETY: device alive; destroyed with the swapchain.
            let s = unsafe { d.create_semaphore(&vk::SemaphoreCreateInfo::default(), None) }
                .call("vkCreateSemaphore")?;
            self.shared
                .set_name(s, &format!("swapchain image {i} copied"));
            self.shared.set_name(image, &format!("swapchain image {i}"));
            self.copied.push(s);
        }
        self.extent = extent;
        Ok((extent.width, extent.height))
    }

    /// Shows a `width` x `height` frame of RGBA bytes, sRGB-encoded, row-major top row
    /// first. A frame of another size than the swapchain is drawn at the top left on
    /// black. Waits until the copy is done.
    pub fn present(&mut self, rgba: &[u8], width: u32, height: u32) -> GpuResult<PresentOutcome> {
        if self.swapchain == vk::SwapchainKHR::null() {
            return Ok(PresentOutcome::NeedsResize);
        }
        let bytes = width as u64 * height as u64 * 4;
        if rgba.len() as u64 != bytes {
            return Err(GpuError::FrameSize {
                width,
                height,
                got: rgba.len() as u64,
            });
        }
        // SAFETY: the swapchain and semaphore are alive; the semaphore is unsignalled
        // (its last wait finished: every submission is waited on).
        let acquired = unsafe {
            self.swapchain_loader.acquire_next_image(
                self.swapchain,
                u64::MAX,
                self.acquired,
                vk::Fence::null(),
            )
        };
        let index = match acquired {
            Ok((index, _suboptimal)) => index,
            Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => return Ok(PresentOutcome::NeedsResize),
            Err(result) => {
                return Err(GpuError::Vulkan {
                    call: "vkAcquireNextImageKHR",
                    result,
                })
            }
        };
        let image = self.images[index as usize];
        let staging = match self.staging.take() {
            Some(s) if s.buffer.size() >= bytes => s,
            _ => Staging::create(&self.shared, "present staging", bytes)?,
        };
        // SAFETY: the mapping holds at least `bytes`; the GPU does not use it now (the
        // previous copy was waited on).
        unsafe {
            let out = std::slice::from_raw_parts_mut(staging.mapped, bytes as usize);
            if is_bgra(self.format.format) {
                for (o, i) in out.chunks_exact_mut(4).zip(rgba.chunks_exact(4)) {
                    o.copy_from_slice(&[i[2], i[1], i[0], 255]);
                }
            } else {
                for (o, i) in out.chunks_exact_mut(4).zip(rgba.chunks_exact(4)) {
                    o.copy_from_slice(&[i[0], i[1], i[2], 255]);
                }
            }
        }
        let recorded = self.record_copy(&staging, image, width, height);
        self.staging = Some(staging);
        recorded?;
        let d = &self.shared.device;
        let wait = [self.acquired];
        let stages = [vk::PipelineStageFlags::TRANSFER];
        let signal = [self.copied[index as usize]];
        let cbs = [self.command_buffer];
        let submit = vk::SubmitInfo::default()
            .wait_semaphores(&wait)
            .wait_dst_stage_mask(&stages)
            .command_buffers(&cbs)
            .signal_semaphores(&signal);
        // SAFETY: the command buffer is recorded; the fence is unsignalled; waiting on
        // it keeps the staging buffer and command buffer free for the next frame.
        unsafe {
            d.queue_submit(self.queue, &[submit], self.fence)
                .call("vkQueueSubmit (present copy)")?;
            d.wait_for_fences(&[self.fence], true, u64::MAX)
                .call("vkWaitForFences")?;
            d.reset_fences(&[self.fence]).call("vkResetFences")?;
        }
        let swapchains = [self.swapchain];
        let indices = [index];
        let present = vk::PresentInfoKHR::default()
            .wait_semaphores(&signal)
            .swapchains(&swapchains)
            .image_indices(&indices);
        // SAFETY: the image was acquired and its copy submitted, signalling `signal`.
        match unsafe { self.swapchain_loader.queue_present(self.queue, &present) } {
            Ok(false) => Ok(PresentOutcome::Presented),
            // Shown, but the swapchain should be rebuilt for the window.
            Ok(true) | Err(vk::Result::ERROR_OUT_OF_DATE_KHR) => Ok(PresentOutcome::NeedsResize),
            Err(result) => Err(GpuError::Vulkan {
                call: "vkQueuePresentKHR",
                result,
            }),
        }
    }

    fn record_copy(
        &self,
        staging: &Staging,
        image: vk::Image,
        width: u32,
        height: u32,
    ) -> GpuResult<()> {
        let d = &self.shared.device;
        let cb = self.command_buffer;
        let range = vk::ImageSubresourceRange {
            aspect_mask: vk::ImageAspectFlags::COLOR,
            base_mip_level: 0,
            level_count: 1,
            base_array_layer: 0,
            layer_count: 1,
        };
        let to_transfer = vk::ImageMemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::empty())
            .dst_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .old_layout(vk::ImageLayout::UNDEFINED)
            .new_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image)
            .subresource_range(range);
        let to_present = vk::ImageMemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(vk::AccessFlags::empty())
            .old_layout(vk::ImageLayout::TRANSFER_DST_OPTIMAL)
            .new_layout(vk::ImageLayout::PRESENT_SRC_KHR)
            .src_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .dst_queue_family_index(vk::QUEUE_FAMILY_IGNORED)
            .image(image)
            .subresource_range(range);
        let copy_w = width.min(self.extent.width);
        let copy_h = height.min(self.extent.height);
        let region = vk::BufferImageCopy {
            buffer_offset: 0,
            buffer_row_length: width,
            buffer_image_height: height,
            image_subresource: vk::ImageSubresourceLayers {
                aspect_mask: vk::ImageAspectFlags::COLOR,
                mip_level: 0,
                base_array_layer: 0,
                layer_count: 1,
            },
            image_offset: vk::Offset3D::default(),
            image_extent: vk::Extent3D {
                width: copy_w,
                height: copy_h,
                depth: 1,
            },
        };
        // SAFETY: the previous submission of this command buffer was waited on; the
        // image is acquired and the staging buffer outlives the submission (waited on).
        unsafe {
            d.reset_command_buffer(cb, vk::CommandBufferResetFlags::empty())
                .call("vkResetCommandBuffer")?;
            d.begin_command_buffer(
                cb,
                &vk::CommandBufferBeginInfo::default()
                    .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .call("vkBeginCommandBuffer")?;
            // The stage the acquire semaphore is waited on, so the layout change follows it.
            d.cmd_pipeline_barrier(
                cb,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::TRANSFER,
                vk::DependencyFlags::empty(),
                &[],
                &[],
                &[to_transfer],
            );
            if copy_w < self.extent.width || copy_h < self.extent.height {
                d.cmd_clear_color_image(
                    cb,
                    image,
                    vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                    &vk::ClearColorValue {
                        float32: [0.0, 0.0, 0.0, 1.0],
                    },
                    &[range],
                );
                let after_clear = vk::MemoryBarrier::default()
                    .src_access_mask(vk::AccessFlags::TRANSFER_WRITE)
                    .dst_access_mask(vk::AccessFlags::TRANSFER_WRITE);
                d.cmd_pipeline_barrier(
                    cb,
                    vk::PipelineStageFlags::TRANSFER,
                    vk::PipelineStageFlags::TRANSFER,
                    vk::DependencyFlags::empty(),
                    &[after_clear],
                    &[],
                    &[],
                );
            }
            d.cmd_copy_buffer_to_image(
                cb,
                staging.buffer.raw,
                image,
                vk::ImageLayout::TRANSFER_DST_OPTIMAL,
                &[region],
            );
            d.cmd_pipeline_barrier(
                cb,
                vk::PipelineStageFlags::TRANSFER,
                vk::PipelineStageFlags::BOTTOM_OF_PIPE,
                vk::DependencyFlags::empty(),
                &[],
                &[],
                &[to_present],
            );
            d.end_command_buffer(cb).call("vkEndCommandBuffer")?;
        }
        Ok(())
    }

    fn destroy_swapchain(&mut self) {
        let d = &self.shared.device;
        // SAFETY: callers waited for the device to be idle, so neither the swapchain's
        // images nor its semaphores are in use.
        unsafe {
            for s in self.copied.drain(..) {
                d.destroy_semaphore(s, None);
            }
            if self.swapchain != vk::SwapchainKHR::null() {
                self.swapchain_loader
                    .destroy_swapchain(self.swapchain, None);
            }
        }
        self.swapchain = vk::SwapchainKHR::null();
        self.images.clear();
        self.extent = vk::Extent2D::default();
    }
}

impl Drop for Presenter {
    fn drop(&mut self) {
        // SAFETY: after wait_idle nothing submitted uses these objects; null handles are
        // ignored by the destroy calls; the surface goes before the window (a field).
        unsafe {
            let _ = self.shared.device.device_wait_idle();
        }
        self.destroy_swapchain();
        let d = &self.shared.device;
        // SAFETY: as above.
        unsafe {
            d.destroy_semaphore(self.acquired, None);
            d.destroy_fence(self.fence, None);
            d.destroy_command_pool(self.command_pool, None);
            self.surface_loader.destroy_surface(self.surface, None);
        }
    }
}

/// An 8-bit BGRA or RGBA format with the sRGB colour space: UNORM preferred, SRGB
/// accepted (the copy stores the host's sRGB bytes as they are in both).
fn choose_format(p: &Presenter) -> GpuResult<vk::SurfaceFormatKHR> {
    // SAFETY: plain query on live handles.
    let formats = unsafe {
        p.surface_loader
            .get_physical_device_surface_formats(p.physical, p.surface)
    }
    .call("vkGetPhysicalDeviceSurfaceFormatsKHR")?;
    let wanted = [
        vk::Format::B8G8R8A8_UNORM,
        vk::Format::R8G8B8A8_UNORM,
        vk::Format::B8G8R8A8_SRGB,
        vk::Format::R8G8B8A8_SRGB,
    ];
    wanted
        .iter()
        .find_map(|&w| {
            formats
                .iter()
                .find(|f| f.format == w && f.color_space == vk::ColorSpaceKHR::SRGB_NONLINEAR)
        })
        .copied()
        .ok_or_else(|| GpuError::MissingFeature {
            device: "the window surface".into(),
            feature: format!("an 8-bit RGBA/BGRA sRGB swapchain format (offers {formats:?})"),
        })
}

fn is_bgra(format: vk::Format) -> bool {
    matches!(
        format,
        vk::Format::B8G8R8A8_UNORM | vk::Format::B8G8R8A8_SRGB
    )
}
