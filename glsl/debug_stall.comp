// Debugging the watchdog and crash markers: a dispatch that runs until the host sets
// the release word of the context's debug buffer (the watchdog does), bounded in any
// case. Recorded by the path tracer before a real dispatch when RenderSettings asks.
#version 460
#include "layout.glsl"

layout(local_size_x = WORKGROUP_SIZE) in;
// Word 0: the crash marker (written by the recorder's fills); word 1: the release;
// word 2: turns spun.
layout(scalar, set = 0, binding = BINDING_DEBUG_CONTROL) coherent volatile buffer DebugControl {
    uint crash_marker;
    uint stall_release;
    uint turns;
};

// Dispatched as 65535 workgroups: every invocation spins up to 65535 turns (llvmpipe
// ends any loop after 65535 iterations), so the whole dispatch lasts minutes unless
// released, after which each remaining invocation returns at its first turn.
void main() {
    for (uint i = 0u; i < 65535u; i++) {
        // Counting each turn is a store the compiler cannot drop; the barrier keeps the
        // release word from being read once and hoisted.
        atomicAdd(turns, 1u);
        memoryBarrierBuffer();
        if (stall_release != 0u) {
            return;
        }
    }
}
