#pragma once
// Chunk compression: "zstd" is one zstd frame, "lz4" the LZ4 frame format (LZ4F), "" none.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "milepost/mcap/records.hpp"

namespace milepost::mcap {

enum class Compression { None, Zstd, Lz4 };

// The Chunk record's `compression` string: "", "zstd" or "lz4".
std::string compression_name(Compression c);
// "none"/"", "zstd", "lz4" -> Compression; nullopt for anything else.
std::optional<Compression> parse_compression(const std::string& text);

// `level` is zstd's level (0: its default); lz4 ignores it.
Bytes compress(Compression c, const uint8_t* data, size_t size, int level = 0);

// Decompresses a chunk's records to exactly `uncompressed_size` bytes. Never allocates more than
// the data actually decompresses to. Throws FormatError at `chunk_offset` for an unknown
// compression, a corrupt stream or a size other than `uncompressed_size`.
Bytes decompress(const std::string& compression, const Bytes& data, uint64_t uncompressed_size,
                 uint64_t chunk_offset);

}  // namespace milepost::mcap
