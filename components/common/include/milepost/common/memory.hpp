#pragma once
// Process-wide allocation policy for programs that move megabyte-sized messages (point clouds,
// MCAP chunks): freed blocks stay in the heap instead of going back to the kernel, so a steady
// stream of large buffers does not fault fresh pages in for every one. Idempotent.
namespace milepost {
void keep_large_blocks_in_heap();
}  // namespace milepost
