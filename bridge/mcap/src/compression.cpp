#include "milepost/mcap/compression.hpp"

#include <lz4frame.h>
#include <zstd.h>

#include <algorithm>
#include <memory>
#include <stdexcept>

namespace milepost::mcap {

std::string compression_name(Compression c) {
  switch (c) {
    case Compression::Zstd: return "zstd";
    case Compression::Lz4: return "lz4";
    case Compression::None: break;
  }
  return "";
}

std::optional<Compression> parse_compression(const std::string& text) {
  if (text.empty() || text == "none") return Compression::None;
  if (text == "zstd") return Compression::Zstd;
  if (text == "lz4") return Compression::Lz4;
  return std::nullopt;
}

Bytes compress(Compression c, const uint8_t* data, size_t size, int level) {
  if (c == Compression::Zstd) {
    Bytes out(ZSTD_compressBound(size));
    const size_t n = ZSTD_compress(out.data(), out.size(), data, size, level == 0 ? ZSTD_CLEVEL_DEFAULT : level);
    if (ZSTD_isError(n)) throw std::runtime_error(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
    out.resize(n);
    return out;
  }
  if (c == Compression::Lz4) {
    LZ4F_preferences_t prefs{};
    prefs.frameInfo.contentSize = size;
    Bytes out(LZ4F_compressFrameBound(size, &prefs));
    const size_t n = LZ4F_compressFrame(out.data(), out.size(), data, size, &prefs);
    if (LZ4F_isError(n)) throw std::runtime_error(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
    out.resize(n);
    return out;
  }
  return Bytes(data, data + size);
}

namespace {

[[noreturn]] void fail(uint64_t chunk_offset, const std::string& what) {
  throw FormatError(chunk_offset, "corrupt chunk at offset " + std::to_string(chunk_offset) + ": " + what);
}

// Grows `out` towards `limit`: at once up to 256 MiB (chunks are a few MiB; one allocation, one
// fill), doubling beyond, so a lying uncompressed_size cannot make us allocate it all.
bool grow(Bytes& out, size_t used, uint64_t limit) {
  if (used < out.size()) return true;
  if (out.size() >= limit) return false;
  constexpr uint64_t kTrusted = 256ULL * 1024 * 1024;
  const uint64_t next = std::min<uint64_t>(limit, std::max<uint64_t>({out.size() * 2, 64 * 1024, std::min(limit, kTrusted)}));
  out.resize(static_cast<size_t>(next));
  return true;
}

void check_size(uint64_t got, uint64_t want, uint64_t chunk_offset) {
  if (got != want) {
    fail(chunk_offset, "records decompress to " + std::to_string(got) + " bytes, uncompressed_size says " +
                           std::to_string(want));
  }
}

// Both decoders write into `out` grown on demand; once it holds uncompressed_size bytes they
// continue into a one-byte probe, so any further output means the size field lied.
Bytes decompress_zstd(const Bytes& in, uint64_t uncompressed_size, uint64_t chunk_offset) {
  std::unique_ptr<ZSTD_DStream, size_t (*)(ZSTD_DStream*)> ds(ZSTD_createDStream(), ZSTD_freeDStream);
  ZSTD_initDStream(ds.get());
  Bytes out;
  size_t used = 0;
  ZSTD_inBuffer input{in.data(), in.size(), 0};
  while (true) {
    uint8_t probe = 0;
    const bool room = grow(out, used, uncompressed_size);
    ZSTD_outBuffer o = room ? ZSTD_outBuffer{out.data(), out.size(), used} : ZSTD_outBuffer{&probe, 1, 0};
    const size_t ret = ZSTD_decompressStream(ds.get(), &o, &input);
    if (ZSTD_isError(ret)) fail(chunk_offset, std::string("zstd: ") + ZSTD_getErrorName(ret));
    if (!room && o.pos != 0) {
      fail(chunk_offset, "records decompress to more than uncompressed_size " + std::to_string(uncompressed_size));
    }
    if (room) used = o.pos;
    if (ret == 0 && input.pos == input.size) break;
    if (input.pos == input.size && o.pos < o.size) fail(chunk_offset, "zstd: truncated frame");
  }
  check_size(used, uncompressed_size, chunk_offset);
  out.resize(used);
  return out;
}

Bytes decompress_lz4(const Bytes& in, uint64_t uncompressed_size, uint64_t chunk_offset) {
  LZ4F_dctx* raw = nullptr;
  if (LZ4F_isError(LZ4F_createDecompressionContext(&raw, LZ4F_VERSION))) fail(chunk_offset, "lz4: no context");
  std::unique_ptr<LZ4F_dctx, LZ4F_errorCode_t (*)(LZ4F_dctx*)> ctx(raw, LZ4F_freeDecompressionContext);
  Bytes out;
  size_t used = 0, in_pos = 0;
  while (true) {
    uint8_t probe = 0;
    const bool room = grow(out, used, uncompressed_size);
    uint8_t* dst = room ? out.data() + used : &probe;
    size_t dst_size = room ? out.size() - used : 1;
    const size_t dst_capacity = dst_size;
    size_t src_size = in.size() - in_pos;
    const size_t ret = LZ4F_decompress(ctx.get(), dst, &dst_size, in.data() + in_pos, &src_size, nullptr);
    if (LZ4F_isError(ret)) fail(chunk_offset, std::string("lz4: ") + LZ4F_getErrorName(ret));
    if (!room && dst_size != 0) {
      fail(chunk_offset, "records decompress to more than uncompressed_size " + std::to_string(uncompressed_size));
    }
    if (room) used += dst_size;
    in_pos += src_size;
    if (ret == 0 && in_pos == in.size()) break;
    if (in_pos == in.size() && dst_size < dst_capacity) fail(chunk_offset, "lz4: truncated frame");
    if (src_size == 0 && dst_size == 0) fail(chunk_offset, "lz4: decoder made no progress");
  }
  check_size(used, uncompressed_size, chunk_offset);
  out.resize(used);
  return out;
}

}  // namespace

Bytes decompress(const std::string& compression, const Bytes& data, uint64_t uncompressed_size,
                 uint64_t chunk_offset) {
  if (compression.empty()) {
    check_size(data.size(), uncompressed_size, chunk_offset);
    return data;
  }
  if (compression == "zstd") return decompress_zstd(data, uncompressed_size, chunk_offset);
  if (compression == "lz4") return decompress_lz4(data, uncompressed_size, chunk_offset);
  fail(chunk_offset, "unsupported compression '" + compression + "'");
}

}  // namespace milepost::mcap
