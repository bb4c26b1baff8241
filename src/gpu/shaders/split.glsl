// Buffers larger than one storage-buffer binding may address (maxStorageBufferRange: 128 MiB on
// lavapipe) are bound as up to four consecutive ranges of 2^CHUNK_SHIFT words of one VkBuffer
// (docs/gpu.md); SPLIT is false where every buffer fits one binding, and the accessors fold to a
// plain load. The bindings: chunk 0 at the buffer's own binding, chunks 1-3 at 9 + 3 k + (0..2)
// for the split buffers k = geometry 0, permutations 1, indices 2, weights 3 (gpu_layout.h).
layout(constant_id = 0) const uint CHUNK_SHIFT = 31u;
layout(constant_id = 1) const bool SPLIT = false;

#define SS_SPLIT_BUFFER(T, name, b0, b1, b2, b3)                                                   \
    layout(std430, binding = b0) readonly buffer name##_0 { T name##0[]; };                         \
    layout(std430, binding = b1) readonly buffer name##_1 { T name##1[]; };                         \
    layout(std430, binding = b2) readonly buffer name##_2 { T name##2[]; };                         \
    layout(std430, binding = b3) readonly buffer name##_3 { T name##3[]; };                         \
    T name(uint i)                                                                                  \
    {                                                                                               \
        if (!SPLIT)                                                                                 \
            return name##0[i];                                                                      \
        uint c = i >> CHUNK_SHIFT, j = i & ((1u << CHUNK_SHIFT) - 1u);                              \
        return c == 0u ? name##0[j] : c == 1u ? name##1[j] : c == 2u ? name##2[j] : name##3[j];    \
    }

SS_SPLIT_BUFFER(float, geom, 2, 9, 10, 11)
