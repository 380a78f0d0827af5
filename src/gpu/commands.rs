//! Recording and submitting work: dispatches with a barrier after each, buffer fills
//! and copies, and named timestamp scopes read back in milliseconds.

use super::context::{Context, MAX_TIMESTAMPS};
use super::resources::{BindGroup, Buffer, Kernel, Readback};
use super::{GpuError, GpuResult, VkCall};
use ash::vk;

/// GPU time of each named scope of one submission, in recording order.
#[derive(Clone, Debug, Default)]
pub struct Timings {
    pub scopes: Vec<(String, f64)>,
}

impl Timings {
    /// Total milliseconds of the scopes called `name`.
    pub fn ms(&self, name: &str) -> f64 {
        self.scopes
            .iter()
            .filter(|(n, _)| n == name)
            .fold(0.0, |a, (_, ms)| a + ms) // an empty f64 sum() is -0.0
    }
}

/// Records commands into the context's command buffer for one submission.
pub struct Recorder<'a> {
    pub(super) ctx: &'a Context,
    pub(super) cb: vk::CommandBuffer,
    scopes: Vec<(String, u32)>,
    next_query: u32,
    /// A scope found the timestamp pool full: the submission fails rather than report
    /// partial timings.
    timestamps_overflowed: bool,
    /// Names of the dispatches recorded, in order (crash marker i names entry i - 1).
    dispatches: Vec<String>,
}

/// A dispatch's workgroup count: given, or read by the GPU from a buffer.
enum Workgroups<'a> {
    Direct(u32),
    Indirect(&'a Buffer, u64),
}

impl Recorder<'_> {
    /// Counts a dispatch (compute or ray tracing) named `name` and has the GPU write its
    /// crash marker once the commands before it have finished. The caller records a
    /// barrier covering its own stage next.
    pub(super) fn mark_dispatch(&mut self, name: &str) {
        self.dispatches.push(name.to_string());
        // SAFETY: recording; the marker buffer lives as long as the context.
        unsafe {
            self.ctx.shared.device.cmd_fill_buffer(
                self.cb,
                self.ctx.markers.buffer.raw,
                0,
                4,
                self.dispatches.len() as u32,
            )
        };
    }

    /// Dispatches `groups` workgroups of `kernel`, then a barrier so the next command
    /// sees its writes.
    pub fn dispatch(&mut self, kernel: &Kernel, group: &BindGroup, push: &[u8], groups: u32) {
        self.dispatch_with(kernel, group, push, Workgroups::Direct(groups));
    }

    /// Dispatches `kernel` with the workgroup count (x, y, z) that earlier commands wrote
    /// at byte `offset` of `args` (vkCmdDispatchIndirect), then a barrier.
    pub fn dispatch_indirect(
        &mut self,
        kernel: &Kernel,
        group: &BindGroup,
        push: &[u8],
        args: &Buffer,
        offset: u64,
    ) {
        self.dispatch_with(kernel, group, push, Workgroups::Indirect(args, offset));
    }

    fn dispatch_with(
        &mut self,
        kernel: &Kernel,
        group: &BindGroup,
        push: &[u8],
        groups: Workgroups,
    ) {
        debug_assert!(push.len() as u32 == kernel.push_constant_size);
        // The crash marker: once the commands before have finished (the barrier after
        // each), the GPU writes this dispatch's index before starting it.
        self.mark_dispatch(kernel.name());
        self.barrier();
        self.bind(
            vk::PipelineBindPoint::COMPUTE,
            vk::ShaderStageFlags::COMPUTE,
            (kernel.raw, kernel.layout, group.raw),
            push,
        );
        let d = &self.ctx.shared.device;
        // SAFETY: the command buffer is recording; kernel and group outlive the
        // submission, which is waited on before `submit` returns.
        unsafe {
            match groups {
                Workgroups::Direct(0) => {}
                Workgroups::Direct(n) => d.cmd_dispatch(self.cb, n, 1, 1),
                Workgroups::Indirect(args, offset) => {
                    d.cmd_dispatch_indirect(self.cb, args.raw, offset)
                }
            }
        }
        self.barrier();
    }

    /// Binds a pipeline, its one descriptor set and its push constants (for `stages`).
    pub(super) fn bind(
        &mut self,
        point: vk::PipelineBindPoint,
        stages: vk::ShaderStageFlags,
        (pipeline, layout, set): (vk::Pipeline, vk::PipelineLayout, vk::DescriptorSet),
        push: &[u8],
    ) {
        let d = &self.ctx.shared.device;
        // SAFETY: recording; the caller's pipeline, layout and set outlive the
        // submission, which is waited on before `submit` returns.
        unsafe {
            d.cmd_bind_pipeline(self.cb, point, pipeline);
            d.cmd_bind_descriptor_sets(self.cb, point, layout, 0, &[set], &[]);
            if !push.is_empty() {
                d.cmd_push_constants(self.cb, layout, stages, 0, push);
            }
        }
    }

    /// Fills `buffer` with the 32-bit `value`.
    pub fn fill(&mut self, buffer: &Buffer, value: u32) {
        // SAFETY: recording; the buffer outlives the submission.
        unsafe {
            self.ctx
                .shared
                .device
                .cmd_fill_buffer(self.cb, buffer.raw, 0, vk::WHOLE_SIZE, value)
        };
        self.barrier();
    }

    /// Fills `bytes` bytes of `buffer` from byte `offset` with the 32-bit `value`.
    pub fn fill_range(&mut self, buffer: &Buffer, offset: u64, bytes: u64, value: u32) {
        // SAFETY: recording; the buffer outlives the submission.
        unsafe {
            self.ctx
                .shared
                .device
                .cmd_fill_buffer(self.cb, buffer.raw, offset, bytes, value)
        };
        self.barrier();
    }

    /// Makes all earlier writes visible to later compute, transfer and indirect-dispatch
    /// commands.
    pub fn barrier(&mut self) {
        let barrier = vk::MemoryBarrier::default()
            .src_access_mask(vk::AccessFlags::SHADER_WRITE | vk::AccessFlags::TRANSFER_WRITE)
            .dst_access_mask(
                vk::AccessFlags::SHADER_READ
                    | vk::AccessFlags::SHADER_WRITE
                    | vk::AccessFlags::TRANSFER_READ
                    | vk::AccessFlags::TRANSFER_WRITE
                    | vk::AccessFlags::INDIRECT_COMMAND_READ,
            );
        let stages = vk::PipelineStageFlags::COMPUTE_SHADER | vk::PipelineStageFlags::TRANSFER;
        // SAFETY: recording a pipeline barrier has no resource lifetime requirements.
        unsafe {
            self.ctx.shared.device.cmd_pipeline_barrier(
                self.cb,
                stages,
                stages | vk::PipelineStageFlags::DRAW_INDIRECT,
                vk::DependencyFlags::empty(),
                &[barrier],
                &[],
                &[],
            )
        };
    }

    /// Runs `f` between two timestamps; its GPU time is reported under `name`.
    pub fn timed<R>(&mut self, name: &str, f: impl FnOnce(&mut Self) -> R) -> R {
        let q = self.next_query;
        let supported = self.ctx.timestamp_valid_bits > 0;
        let can_time = q + 2 <= MAX_TIMESTAMPS && supported;
        if supported && !can_time {
            self.timestamps_overflowed = true;
        }
        if can_time {
            self.write_timestamp(q);
        }
        let r = f(self);
        if can_time {
            self.write_timestamp(q + 1);
            self.next_query += 2;
            self.scopes.push((name.to_string(), q));
        }
        r
    }

    fn write_timestamp(&mut self, query: u32) {
        // SAFETY: the query pool was reset on the host before recording.
        unsafe {
            self.ctx.shared.device.cmd_write_timestamp(
                self.cb,
                vk::PipelineStageFlags::BOTTOM_OF_PIPE,
                self.ctx.query_pool,
                query,
            )
        };
    }

    /// Copies `buffer` (up to the readback's size) into `readback`.
    pub fn read_back(&mut self, buffer: &Buffer, readback: &Readback) {
        let size = buffer.size().min(readback.size());
        self.copy(buffer.raw, readback.raw(), 0, 0, size);
    }

    fn copy(
        &mut self,
        src: vk::Buffer,
        dst: vk::Buffer,
        src_offset: u64,
        dst_offset: u64,
        size: u64,
    ) {
        let region = vk::BufferCopy {
            src_offset,
            dst_offset,
            size,
        };
        // SAFETY: recording; both buffers outlive the submission.
        unsafe {
            self.ctx
                .shared
                .device
                .cmd_copy_buffer(self.cb, src, dst, &[region])
        };
        self.barrier();
    }
}

impl Context {
    /// Records commands with `record`, submits them, waits, and returns the timings.
    pub fn submit(
        &self,
        record: impl FnOnce(&mut Recorder) -> GpuResult<()>,
    ) -> GpuResult<Timings> {
        let d = &self.shared.device;
        if self.poisoned.get() {
            return Err(GpuError::Timeout {
                seconds: self.timeout.map_or(0.0, |t| t.as_secs_f64()),
                reached: "(an earlier submission that never finished)".into(),
            });
        }
        self.set_marker_words([0, 0]);
        // SAFETY: the previous submission was waited on, so the command buffer and the
        // query pool are free to reset.
        unsafe {
            d.reset_query_pool(self.query_pool, 0, MAX_TIMESTAMPS);
            d.reset_command_buffer(self.command_buffer, vk::CommandBufferResetFlags::empty())
                .call("vkResetCommandBuffer")?;
            d.begin_command_buffer(
                self.command_buffer,
                &vk::CommandBufferBeginInfo::default()
                    .flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT),
            )
            .call("vkBeginCommandBuffer")?;
        }
        let mut rec = Recorder {
            ctx: self,
            cb: self.command_buffer,
            scopes: Vec::new(),
            next_query: 0,
            timestamps_overflowed: false,
            dispatches: Vec::new(),
        };
        let recorded = record(&mut rec);
        // SAFETY: ends the recording begun above, even when `record` failed.
        unsafe { d.end_command_buffer(self.command_buffer) }.call("vkEndCommandBuffer")?;
        recorded?;
        if rec.timestamps_overflowed {
            return Err(GpuError::TimestampsExhausted {
                scopes: rec.scopes.len() + 1,
                max: MAX_TIMESTAMPS / 2,
            });
        }
        let dispatches = std::mem::take(&mut rec.dispatches);
        let lost = |result: vk::Result, call: &'static str| {
            if result == vk::Result::ERROR_DEVICE_LOST {
                GpuError::DeviceLost {
                    last_dispatch: self.reached(&dispatches),
                }
            } else {
                GpuError::Vulkan { call, result }
            }
        };
        let cbs = [self.command_buffer];
        let submit = vk::SubmitInfo::default().command_buffers(&cbs);
        let wait_ns = self
            .timeout
            .map_or(u64::MAX, |t| t.as_nanos().min(u64::MAX as u128) as u64);
        // SAFETY: the command buffer is fully recorded; the fence is unsignalled.
        unsafe {
            d.queue_submit(self.queue, &[submit], self.fence)
                .map_err(|e| lost(e, "vkQueueSubmit"))?;
            match d.wait_for_fences(&[self.fence], true, wait_ns) {
                Ok(()) => {}
                Err(vk::Result::TIMEOUT) => return Err(self.watchdog_fired(&dispatches)),
                Err(e) => return Err(lost(e, "vkWaitForFences")),
            }
            d.reset_fences(&[self.fence]).call("vkResetFences")?;
        }
        let mut timings = Timings::default();
        if rec.next_query > 0 {
            let mut ticks = vec![0u64; rec.next_query as usize];
            // SAFETY: the submission finished, so every written query is available.
            unsafe {
                d.get_query_pool_results(
                    self.query_pool,
                    0,
                    &mut ticks,
                    vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT,
                )
            }
            .call("vkGetQueryPoolResults")?;
            let mask = if self.timestamp_valid_bits >= 64 {
                u64::MAX
            } else {
                (1u64 << self.timestamp_valid_bits) - 1
            };
            let period = self.info().timestamp_period_ns as f64;
            for (name, q) in rec.scopes {
                let t0 = ticks[q as usize] & mask;
                let t1 = ticks[q as usize + 1] & mask;
                timings
                    .scopes
                    .push((name, t1.wrapping_sub(t0) as f64 * period * 1e-6));
            }
        }
        Ok(timings)
    }

    /// "'NAME' (dispatch K of N)" from the crash marker, or the last recorded dispatch
    /// when the GPU wrote none.
    fn reached(&self, dispatches: &[String]) -> String {
        let k = self.marker_words()[0] as usize;
        match dispatches.get(k.wrapping_sub(1)) {
            Some(name) if k == dispatches.len() => {
                format!("'{name}' (dispatch {k} of {k}, the last recorded)")
            }
            Some(name) => format!(
                "'{name}' (dispatch {k} of {}; the last recorded was '{}')",
                dispatches.len(),
                dispatches[dispatches.len() - 1]
            ),
            None => format!(
                "no dispatch (no crash marker written; the last recorded was '{}')",
                dispatches.last().map_or("(none)", |n| n.as_str())
            ),
        }
    }

    /// The submission outlived the watchdog: names the dispatch reached, releases a
    /// dispatch stalled on purpose, and waits briefly for it so the context stays
    /// usable; if it still runs, the context is poisoned.
    fn watchdog_fired(&self, dispatches: &[String]) -> GpuError {
        let reached = self.reached(dispatches);
        let mut words = self.marker_words();
        words[1] = 1;
        self.set_marker_words(words);
        let d = &self.shared.device;
        // SAFETY: the fence belongs to this submission; waiting has no other effect.
        let finished = unsafe { d.wait_for_fences(&[self.fence], true, 5_000_000_000) }.is_ok();
        if finished {
            // SAFETY: the fence is signalled and no submission uses it.
            let _ = unsafe { d.reset_fences(&[self.fence]) };
        } else {
            self.poisoned.set(true);
        }
        GpuError::Timeout {
            seconds: self.timeout.map_or(0.0, |t| t.as_secs_f64()),
            reached,
        }
    }

    fn marker_words(&self) -> [u32; 2] {
        let mut w = [0u32; 2];
        // SAFETY: the mapping is 8 bytes of host-coherent memory; the GPU only writes
        // whole words of it, so a read sees the old or the new word.
        unsafe { std::ptr::copy_nonoverlapping(self.markers.mapped, w.as_mut_ptr().cast(), 8) };
        w
    }

    fn set_marker_words(&self, w: [u32; 2]) {
        // SAFETY: as in `marker_words`; a host write while a kernel polls word 1 is the
        // intended use (the kernel polls it with atomics).
        unsafe { std::ptr::copy_nonoverlapping(w.as_ptr().cast(), self.markers.mapped, 8) };
    }

    /// Writes `bytes` into `buffer` at `offset` through a staging buffer.
    pub fn upload(&self, buffer: &Buffer, offset: u64, bytes: &[u8]) -> GpuResult<()> {
        if bytes.is_empty() {
            return Ok(());
        }
        let staging =
            self.create_staging(&format!("{} (upload)", buffer.name()), bytes.len() as u64)?;
        // SAFETY: the mapping is at least bytes.len() long and not used by the GPU yet.
        unsafe { std::ptr::copy_nonoverlapping(bytes.as_ptr(), staging.mapped, bytes.len()) };
        self.submit(|rec| {
            rec.copy(
                staging.buffer.raw,
                buffer.raw,
                0,
                offset,
                bytes.len() as u64,
            );
            Ok(())
        })?;
        Ok(())
    }

    /// Reads a whole buffer back.
    pub fn download_bytes(&self, buffer: &Buffer) -> GpuResult<Vec<u8>> {
        let size = buffer.size();
        let staging = self.create_staging(&format!("{} (download)", buffer.name()), size)?;
        self.submit(|rec| {
            rec.copy(buffer.raw, staging.buffer.raw, 0, 0, size);
            Ok(())
        })?;
        let mut out = vec![0u8; size as usize];
        // SAFETY: the copy finished (submit waits) and the mapping holds `size` bytes.
        unsafe { std::ptr::copy_nonoverlapping(staging.mapped, out.as_mut_ptr(), size as usize) };
        Ok(out)
    }

    /// Reads a whole buffer back as `T`s (trailing bytes that do not fill a `T` dropped).
    pub fn download<T: bytemuck::Pod>(&self, buffer: &Buffer) -> GpuResult<Vec<T>> {
        let bytes = self.download_bytes(buffer)?;
        let n = bytes.len() / std::mem::size_of::<T>();
        Ok(bytemuck::pod_collect_to_vec(
            &bytes[..n * std::mem::size_of::<T>()],
        ))
    }

    /// Fills a whole buffer with the 32-bit `value`.
    pub fn fill_buffer(&self, buffer: &Buffer, value: u32) -> GpuResult<()> {
        self.submit(|rec| {
            rec.fill(buffer, value);
            Ok(())
        })?;
        Ok(())
    }
}
